# Open channel (docs/boundaries.md): water 5 cm deep flowing at 0.1 m/s over a flat,
# frictionless-looking bed 0.4 m long; an inlet at x = 0 feeds it, an outlet at x = 0.4
# takes it out through a hydrostatic buffer.  Checks: the volume settles, q_out = q_in
# (flux gauges and particle counts), nothing leaves but through the outlet.
#
#   launch/run cases/channel.yaml              # 2 ranks: the inlet on one, the outlet on the other
#   launch/run -n 1 cases/channel.yaml --set time.end=0.5
name: channel
domain:
  lower: [-0.04, -0.03]
  upper: [0.44, 0.12]
particles:
  l0: 0.005
fluid:
  - lower: [0.0, 0.0]
    upper: [0.4, 0.05]
    velocity: [0.1, 0.0]     # flowing at the inflow speed from the start
walls:
  - type: polyline           # the bed, under the inflow rows and past the outlet
    points: [[-0.03, 0.0], [0.43, 0.0]]
inlets:
  - name: in
    points: [[0.0, 0.05], [0.0, 0.0]]    # fluid on the left of travel (+x)
    velocity: 0.1                        # q = 0.1 m/s x 0.05 m = 0.005 m^2/s
outlets:
  - name: out
    points: [[0.4, 0.0], [0.4, 0.1]]     # fluid on the left of travel (-x)
    buffer: 4.0
    level: 0.05                          # the tailwater: the channel keeps its depth
scheme:
  preset: improved
time:
  end: 2.0
  dt_max: 2.0e-3
output:
  interval: 0.1
  probe_interval: 0.01
probes:
  - name: p_bed
    position: [0.2, 0.0]                 # rho g h = 490.5 Pa
monitors:
  - {name: q_in, type: flux, line: [[0.0, 0.1], [0.0, 0.0]]}
  - {name: q_out, type: flux, line: [[0.38, 0.1], [0.38, 0.0]]}
  - {name: h_mid, type: elevation, at: 0.2}
  - {name: created, type: created, of: in}
  - {name: removed, type: removed, of: out}
  - {name: lost, type: removed, of: domain}
