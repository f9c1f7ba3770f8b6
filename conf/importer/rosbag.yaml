# stage=import of ROS 1 / ROS 2 bags (layout: docs/DATA.md; defaults, topics included:
# tactile_lfd/data/schema.py, ImporterConfig)
#   python run.py stage=import data=recorded [data.root=DIR] importer.src=PATH
defaults:
  - importer_schema
