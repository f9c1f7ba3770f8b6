# What the real two-arm rig does not know exactly, drawn once per episode from the task's
# random state (tactile_lfd/sim/uncertainty.py); ranges are half-widths (uniform in [-a, a])
# unless noted. Sources and judgements: docs/TASK.md. Schema: tactile_lfd/sim/uncertainty_schema.py.
defaults:
  - uncertainty_schema

name: rig
table_height: 0.003        # m: table top in the robots' frame (height calibration)
table_tilt_deg: 0.5        # deg, uniform in [0, a] about a random horizontal axis
arm_position: 0.002        # m per axis: each arm's base-frame translation error
arm_angle_deg: 0.2         # deg per axis: each arm's base-frame rotation error
tip_mount: 0.0005          # m per axis: TacTip mounting offset on the flange
object_diameter: 0.03      # relative: the vial's (and every object's) diameter
object_mass: 0.2           # relative
object_friction: 0.1       # relative
table_friction: 0.2        # relative
