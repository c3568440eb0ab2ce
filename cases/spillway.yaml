# The ogee spillway of Chatila & Tabbara (2004), the source paper's third case
# (method.md section 7): a USACE-WES standard crest, design head Hd = 0.0508 m, vertical
# upstream face, weir height 0.20 m, 60-degree chute, zero bed slope.  Water starts level
# at Hd over the crest and at rest; an inlet 0.5 m upstream feeds it at 0.1025 m/s (the
# paper's figure, reached over a 0.15 s ramp; q = 0.0256 m^2/s over the inlet's 0.25 m,
# consistent with the weir formula: pmps/data/usace_wes_crest_geometry_vertical_face.csv
# and the estimates in the source's chatila_tabbara_2004_derived_estimates.csv put P near
# 0.20 m).  What spills runs down the chute and leaves through the outlet at its end.
#
#   launch/run cases/spillway.yaml                             # 2 ranks, l0 = 2.5 mm, ~8 min
#   launch/run cases/spillway.yaml --set particles.l0=0.005    # a quick look, ~1 min
#   .venv/bin/python -m pmps plot runs/spillway                # nappe, crest pressures
#
# Gauges (probes.csv): head, the water level 4 Hd upstream above the crest [m] (the
# highest particle; head_piezometric, the level its pressure stands for); q_in, the
# flux 5 cm past the inlet; q_crest, over the crest; q_out, across the chute near its end
# [m^2/s per metre of width]; created / removed, the inlet's and the outlet's particles.
name: spillway
domain:
  lower: [-0.58, -0.03]      # room for the original preset's dummy rows too
  upper: [0.3, 0.4]
particles:
  # 2.5 mm (Hd = 20 l0): steady from about 1 s, the head within 4 % of Hd; at 5 mm it
  # stands 5-6 % over (docs/validation.md, "Spillway")
  l0: 0.0025
fluid:
  # the reservoir, level at 0.2508 m (Hd over the crest), the weir cutting it; its x
  # extent a whole number of l0 from the face (97 at 5 mm, 194 at 2.5 mm), so the lattice
  # stands l0/2 off the face as off the floor
  - lower: [-0.499326, 0.0]
    upper: [0.0, 0.2508]
    fit_walls: true
walls:
  - type: path               # the bed under the inflow rows, the weir's face, the crest
    start: [-0.55, 0.0]      # and the chute, the fluid above (on the left of travel)
    path:
      - line: [-0.014326, 0.0]                 # the face's foot: x = -0.282 Hd
      - wes_crest: {apex: [0.0, 0.2], design_head: 0.0508, chute_angle: 60, chute_to: 0.05}
inlets:
  - name: in
    # flowing in +x, down to the bed: its columns are laid from there, in line with the
    # reservoir's rows (docs/boundaries.md)
    points: [[-0.499326, 0.25], [-0.499326, 0.0]]
    velocity: 0.1025
    ramp: 0.15               # the inflow starts from rest over 0.15 s (not impulsively)
outlets:
  - name: out                # below the chute's end (x = 0.1354 m, y = 0.05 m)
    points: [[0.1354, 0.05], [0.3, 0.05]]
physics:
  viscosity: 1.0e-6
scheme:
  preset: improved
  # the pull of the 1 ms step at every step, so the head does not depend on the step the
  # Courant limit picks: without it the head fell from 1.065 to 1.047 Hd at Courant 0.3
  # and below Hd, the reservoir draining, at 0.15
  # (docs/validation.md, "The head, the pull and l0")
  gamma_step: 1.0e-3
  # the wall reads the fluid's pressure carried with rho (g - a), a the fluid's
  # acceleration: over the crest's tight upstream arc (radius 0.2 Hd) that is the
  # centripetal drop that holds the flow to the wall (head 1.054 / 1.038 Hd against
  # 1.065 / 1.044 at 5 / 2.5 mm; docs/validation.md, "The wall's pressure on the crest")
  wall_pressure: dynamic
time:
  end: 3.0
  dt_max: 1.0e-3
  # 200 steps at rest before t = 0: the water takes the scheme's hydrostatic state, so with
  # the ramp the pressure at t = 0.01 s is the still reservoir's (docs/validation.md)
  settle: 200
output:
  interval: 0.1
  probe_interval: 0.01
probes:
  - name: p_bed              # the reservoir's floor, 0.25 m upstream of the face
    position: [-0.25, 0.0]
  - name: p_apex             # the crest's apex
    position: [0.0, 0.2]
monitors:
  - {name: head, type: elevation, at: -0.2032, origin: 0.2}
  # the same head as a stilling well on a bed tapping reads it: z + P/(rho g) of the
  # water there, which a rough surface's crests do not lift (docs/validation.md)
  - {name: head_piezometric, type: elevation, at: -0.2032, origin: 0.2, method: piezometric}
  - {name: q_in, type: flux, line: [[-0.45, 0.35], [-0.45, 0.0]]}
  - {name: q_crest, type: flux, line: [[0.0, 0.35], [0.0, 0.2]]}
  - {name: q_out, type: flux, line: [[0.1633, 0.1017], [0.12, 0.0767]]}
  - {name: created, type: created, of: in}
  - {name: removed, type: removed, of: out}
  - {name: lost, type: removed, of: domain}
