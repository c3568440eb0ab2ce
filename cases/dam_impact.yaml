# The dam break of cases/dam_break.yaml (Koshizuka & Oka 1996, Martin & Moyce 1952: a water
# column a = 0.146 m wide and 2a high in a tank 4a long), with the step term's weight alpha
# 0.1 and the corrected gradient on every row, read where its water hits the far wall
# (issue 16): four pressure sensors on the far wall's surface at 3, 15, 30 and 80 mm above
# the floor, each reading the mean wall pressure over a 6 mm face (probes[*].face), and the
# load of the water on the far wall: its x force and its moment about the wall's foot.
# probes.csv has a row every step, so no step's reading of the impact is lost.
# The surge reaches the far wall at t = 0.257 s (0.254 s at 2 mm), runs up it and falls
# back onto the water below (a second, slower load peak near 0.75 s); P80 is dry again
# from about 0.9 s. Measured figures and what the step-to-step jumps come from:
# docs/validation.md, 'Impact on the far wall'.
# l0 = 0.004 m: 36 x 73 = 2628 fluid particles; --set particles.l0=0.002 gives 73 x 146.
#
#   launch/run cases/dam_impact.yaml                                   # 2 ranks, to 1 s
#   launch/run cases/dam_impact.yaml --set particles.l0=0.002 --out runs/dam_impact_2mm
#   .venv/bin/python -m pmps plot runs/dam_impact                      # histories with noise
#   .venv/bin/python -m benchmarks.impact runs/dam_impact runs/dam_impact_2mm
#   (launch/bench --impact: 8, 4 and 2 mm on three lattices each, their means compared; add
#    --setting 'impact_l0=[0.004,0.002,0.001]' --setting impact_end=0.36 for 4, 2 and 1 mm)
name: dam_impact
domain:
  lower: [-0.05, -0.05]
  upper: [0.634, 2.2]
particles:
  l0: 0.004
fluid:
  - lower: [0.0, 0.0]
    upper: [0.146, 0.292]
walls:
  - type: rectangle          # wall surfaces x = 0, x = 4a = 0.584, y = 0; open top, 2 m high
                             # (at 2 mm the run-up's spray reaches 1.6 m near 0.8 s)
    lower: [0.0, 0.0]
    upper: [0.584, 2.0]
    open_top: true
physics:
  density: 1000.0
  viscosity: 1.0e-6
  gravity: [0.0, -9.81]
scheme:
  preset: improved
  clamp_negative: true       # the safeguards of cases/dam_break.yaml (violent flow)
  collision: true
  compressibility: 1.0e-6     # and its compressibility on short times
  compressibility_memory: 0.2
  alpha: 0.1                 # a softer step term than the preset's 0.2: the wall's loads and
                             # probes converge better and jump less; the floor under the
                             # collapsing column gets noisier, so dam_break*.yaml keep 0.2
  surface_ramp: 4            # a PPE row goes between P = 0 and its Laplacian over 4 steps when
                             # its surface flag flips: the impact's largest jumps came with
                             # such flips
  step_fall: 0.9             # the source terms' reference step falls by at most 10 % a step:
                             # a step the Courant limit halves at once (a particle thrown out
                             # of the impact) no longer doubles the step term's pressure
  gradient_min_det: 0.0      # the corrected gradient on every row, the truncated ones under
                             # the free surface too: eq. 4 there took 4.5 J/m of the surge's
                             # energy by the impact at 4 mm (3.1 at 2 mm), so what reached the
                             # wall depended on l0; corrected, 0.5 J/m
time:
  end: 1.0
  dt_max: 1.0e-3
output:
  interval: 0.02
  probe_interval: 0.0        # a probes.csv row every step
probes:                      # on the far wall's surface x = 0.584, a 6 mm face each (the
  - {name: P3, position: [0.584, 0.003], face: 0.006}     # largest centred 3 mm up that
  - {name: P15, position: [0.584, 0.015], face: 0.006}    # stays on the wall)
  - {name: P30, position: [0.584, 0.030], face: 0.006}
  - {name: P80, position: [0.584, 0.080], face: 0.006}
monitors:                    # the far wall's load [N and N m per metre of width]
  - {name: wall_Fx, type: force, wall: 0, axis: 0, box: [[0.574, 0.0001], [0.594, 2.1]]}
  - {name: wall_M, type: force, wall: 0, moment: [0.584, 0.0], box: [[0.574, 0.0001], [0.594, 2.1]]}
  - name: front              # the surge front on the floor, as in cases/dam_break.yaml
    type: extent
    axis: 0
    band_axis: 1
    band_from: 0.0
    band: 2.0
    origin: 0.0
    particle_radius: true
    reference: martin_moyce_1952_front_n2_2_table2.csv
    scale: 0.146
