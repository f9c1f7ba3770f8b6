# @package _global_
# The paper's network (section III-D), the default: tile fusion (46, 16, 16) -> conv_fcn.
# The other variants of the comparison study (section IV-F) are the files beside this one:
#   python run.py -m variant=proposed,flatten,frozen_tactile,proprio_only
# This one changes nothing: fusion=tile brings policy=conv_fcn (conf/fusion/tile.yaml).
