# Every job a Ray task on a running cluster (hydra/launcher=ray_cluster; pip install 'warpdem[ray]'):
#   ray start --head --port 6379                 # on the head node
#   ray start --address HEAD:6379                # on each worker node
#   warpdem calibrate launcher=ray launcher.address=HEAD:6379
# All nodes need warpdem installed and the out_dir on a shared file system.
name: ray_cluster
address: auto          # HEAD:6379, ray://HEAD:10001 (Ray Client), or auto on a node of the cluster
num_cpus: 1            # per job
num_gpus: 1            # per job; 0 on CPU-only nodes (with app device=cpu)
settings:
  ray:
    init: {address: "${launcher.address}"}
    remote: {num_cpus: "${launcher.num_cpus}", num_gpus: "${launcher.num_gpus}"}
overrides: []          # more hydra.launcher.* overrides, e.g. ["+hydra.launcher.ray.remote.memory=4e9"]
