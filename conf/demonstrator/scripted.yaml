# The scripted expert standing in for the paper's teleoperator: approach (blind by default:
# at the nominal centre, as the policy, which has no vision, must), lower to the desk, close
# until contact, squeeze, roll-and-lift, hold, re-grasp after a drop; reacts to
# proprioception and tactile frames only.
# Schema and units: tactile_lfd/demos/schema.py (metres, radians, seconds).
defaults:
  - scripted_schema

params:
  sight: false          # true: approach where the object is seen (its initial pose, once)
  blind_margin: 0.02
  profile: linear        # constant-speed moves (min_jerk: at rest at both ends of each move)
  approach_time: 0.7
  lower_time: 0.4
  wide: 0.045            # each tip's start distance from the grasp centre (fits 28.6 mm)
  desk_press: 0.001
  close_speed: 0.03
  touch_depth: 3.0e-4
  min_gap: 0.037
  squeeze_depth: 0.003
  squeeze_time: 0.8
  squeeze_gain: 8.0
  yaw_gain: 5.0
  yaw_tolerance: 0.035   # rad: squeeze until the tips face the contact patches (or squeeze_time)
  roll: 0.8              # the feasibility probe's roll (rad)
  roll_close: 5.0e-4
  roll_time: 1.0
  lift: 0.06
  lift_time: 1.0
  hold_squeeze: 0.0025
  hold_depth: 0.003
  depth_band: [0.0015, 0.005]
  band_speed: 0.01
  release_depth: 2.0e-4
  lost_time: 0.4
  open_time: 0.5
  depth_per_intensity: 0.045
  variability:
    tempo: [0.8, 1.25]
    pause_probability: 0.5
    pause: [0.05, 0.3]
    tremor_position: 2.0e-4
    tremor_angle: 0.01
    tremor_time: 0.25
    sight_position: 0.0015
    sight_yaw: 0.052
  execution_noise:       # DART: perturb the executed command, record the one meant
    position: 0.0
    angle: 0.0
    time: 0.2
