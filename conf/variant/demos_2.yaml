# @package _global_
# Data efficiency (experiment=comparison): the proposed network trained on 2 demonstration(s),
# for the same number of optimiser steps as on the default 5 (200 epochs x 5 / 2), and
# evaluated on initial_pose only (the curve's protocol). Validation and test use the same
# held-out demonstrations at every point (data.num_heldout_demos).
data:
  num_demos: 2
policy:
  max_epochs: 500
eval:
  protocols: [initial_pose]
