# A running Ray cluster (pip install 'warpdem[ray]'), one Ray task per job. Start the cluster
# first: `ray start --head --port 6379` on the head, `ray start --address HEAD:6379` on each
# worker; all nodes must see the sweep directory (shared file system) and have warpdem installed.
# address: auto joins the cluster this machine belongs to; HOST:6379 a head node;
# ray://HOST:10001 through Ray Client.
defaults:
  - warpdem_ray
  - _self_
ray:
  init:
    address: auto
  remote:
    num_cpus: 1
    num_gpus: 1
