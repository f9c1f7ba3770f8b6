# @package _global_
# Data efficiency (experiment=comparison): the proposed network trained on 10 demonstration(s),
# evaluated on initial_pose only (the curve's protocol). Validation and test use the same
# held-out demonstrations at every point (data.num_heldout_demos).
data:
  num_demos: 10
eval:
  protocols: [initial_pose]
