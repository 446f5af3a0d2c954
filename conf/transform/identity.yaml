# Raw values: shows the paper's failure case (Fig. 3B).
defaults:
  - /schema/transform/identity@_here_
  - _self_
channels: [u, v, w, wx, wy, wz]
