# Two Franka Panda arms under Cartesian impedance control (tactile_lfd/sim/panda/, docs/ROBOT.md):
# the arm's settings are the schema's defaults (tactile_lfd/sim/schema.py, ArmConfig).
defaults:
  - robot_schema

name: panda
arm: {}
