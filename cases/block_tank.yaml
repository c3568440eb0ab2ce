# Still water around a block standing on the floor (issue 16): the hydrostatic tank
# (cases/hydrostatic.yaml, water 0.3 m deep, 0.6 m wide) with a closed block 0.1 m wide
# and 0.1 m high resting on the middle of its floor; the block cuts the water (fit_walls).
# Where the block meets the floor the two walls form one solid: no wall particle is left
# inside it (the block's base row and the floor's row under the block are not made).
# Checks: every wall particle of the block and the floor reads rho g (depth) at t = 2 s;
# the force monitors give the load on the left wall (rho g H^2 / 2 = 441.45 N per metre)
# and on the block.
#
#   launch/run cases/block_tank.yaml                 # 2 ranks, 2 s of physical time
#   launch/run cases/block_tank.yaml --set scheme.wall_pressure=extrapolated
name: block_tank
domain:
  lower: [-0.06, -0.06]
  upper: [0.66, 0.5]
particles:
  l0: 0.01
fluid:
  - lower: [0.0, 0.0]
    upper: [0.6, 0.3]
    fit_walls: true            # the block cuts the water
walls:
  - type: rectangle            # the tank: wall surfaces x = 0, x = 0.6, y = 0; open top
    lower: [0.0, 0.0]
    upper: [0.6, 0.4]
    open_top: true
  - type: polyline             # the block, its base on the floor line, fluid outside
    points: [[0.25, 0.0], [0.35, 0.0], [0.35, 0.1], [0.25, 0.1], [0.25, 0.0]]
    fluid_side: right
physics:
  density: 1000.0
  viscosity: 1.0e-6
  gravity: [0.0, -9.81]
scheme:
  preset: improved
  # the pull of the 1 ms step at every step: still water stays still when dt_max is
  # lowered (docs/schemes.md, "The pull and the time step")
  gamma_step: 1.0e-3
time:
  end: 2.0
  courant: 0.2
  dt_max: 1.0e-3
output:
  interval: 0.1
probes:
  - name: floor              # the floor, halfway between the left wall and the block
    position: [0.125, 0.0]
  - name: foot               # the floor beside the block's foot
    position: [0.24, 0.0]
  - name: top                # the middle of the block's top
    position: [0.3, 0.1]
monitors:                    # loads of the water [N and N m per metre]
  - {name: left_Fx, type: force, wall: 0, axis: 0, box: [[-0.01, 0.0001], [0.01, 0.5]]}
  - {name: left_M0, type: force, wall: 0, moment: [0.0, 0.0], box: [[-0.01, 0.0001], [0.01, 0.5]]}
  - {name: floor_Fy, type: force, wall: 0, axis: 1, box: [[0.0, -0.01], [0.6, 0.0001]]}
  - {name: block_Fx, type: force, wall: 1, axis: 0}
  - {name: block_Fy, type: force, wall: 1, axis: 1}
  - {name: block_M, type: force, wall: 1, moment: [0.25, 0.0]}
