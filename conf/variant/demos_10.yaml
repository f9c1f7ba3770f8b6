# @package _global_
# Data efficiency (experiment=comparison): the proposed network trained on 10 demonstration(s).
data:
  num_demos: 10
