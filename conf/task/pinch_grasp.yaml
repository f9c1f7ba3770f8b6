# The bimanual pinch grasp of a cylinder lying on the table (the paper's vial by default):
# the schema's defaults (tactile_lfd/sim/schema.py, TaskConfig; metres, kilograms, newtons,
# seconds), e.g. task.object.name=marker task.object.mass=0.02.
defaults:
  - task_schema
  # the rig's per-episode errors (conf/task/uncertainty/), drawn by default (docs/TASK.md);
  # task/uncertainty=none gives the nominal rig (the task before issue 12)
  - uncertainty: rig
