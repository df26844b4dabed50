# Ray (pip install 'warpdem[ray]'): connects to a running cluster (ray start --head ...), one GPU
# per job. address: "auto" joins the local cluster; "ray://host:10001" a remote one.
defaults:
  - ray
  - _self_
ray:
  init:
    address: auto
  remote:
    num_cpus: 4
    num_gpus: 1
