# Hydrostatic tank (method.md section 7, case 1): water 0.3 m deep at rest in a tank
# 0.6 m wide.  Check: probe A at the middle of the floor reads rho g H = 2943 Pa.
#
#   launch/run cases/hydrostatic.yaml                  # 2 ranks, 2 s of physical time
#   launch/run -n 1 cases/hydrostatic.yaml --set particles.l0=0.005
#
#   launch/run cases/hydrostatic.yaml --set time.end=10              # settles: RMS speed ~1 mm/s
#   launch/run cases/hydrostatic.yaml --set scheme.preset=original   # Koshizuka & Oka 1996
name: hydrostatic
domain:
  lower: [-0.06, -0.06]
  upper: [0.66, 0.5]
particles:
  l0: 0.01
fluid:
  - lower: [0.0, 0.0]
    upper: [0.6, 0.3]
walls:
  - type: rectangle        # wall surfaces x = 0, x = 0.6, y = 0; open at the top
    lower: [0.0, 0.0]
    upper: [0.6, 0.4]
    open_top: true
physics:
  density: 1000.0
  viscosity: 1.0e-6
  gravity: [0.0, -9.81]
scheme:
  # The improved scheme for water that comes to rest: the paper's scheme (one wall layer,
  # step+relax source, two-radius surface rule, Wendland kernel, corrected gradient,
  # hydrostatic rows at the concave corners) without shifting, the free-surface rows'
  # dP/dn fitted along their normal with the surface half a spacing above them, and an
  # artificial viscosity at the particle scale: over 10 s the water settles (its figures:
  # docs/validation.md).  --set scheme.preset=improved gives the paper's scheme with
  # shifting, the dam break's; for the original Koshizuka-Oka scheme with its safeguards
  # run with --set scheme.preset=original.
  # Any scheme key given here overrides the preset (python -m pmps keys lists them).
  preset: still_water
  # the pull of the 1 ms step at every step: still water stays still when dt_max is
  # lowered (docs/schemes.md, "The pull and the time step")
  gamma_step: 1.0e-3
time:
  end: 2.0
  settle: 2000           # damped steps at rest before t = 0 (2 s at dt_max)
  courant: 0.2
  dt_max: 1.0e-3
output:
  interval: 0.1
probes:
  - name: A
    position: [0.3, 0.0]   # middle of the floor surface
