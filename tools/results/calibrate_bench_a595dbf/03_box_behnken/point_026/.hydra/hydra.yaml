hydra:
  run:
    dir: outputs/${hydra:runtime.choices.experiment}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: /work/main/outputs/calibrate/study_bench_a595dbf/03_box_behnken
    subdir: point_026
  launcher:
    _target_: hydra_plugins.hydra_joblib_launcher.joblib_launcher.JoblibLauncher
    n_jobs: 2
    backend: null
    prefer: processes
    require: null
    verbose: 0
    timeout: null
    pre_dispatch: 2*n_jobs
    batch_size: auto
    temp_folder: null
    max_nbytes: null
    mmap_mode: r
  sweeper:
    _target_: hydra_plugins.warpdem_doe_sweeper.doe_sweeper.DoeSweeper
    spec: /work/main/outputs/calibrate/study_bench_a595dbf/03_box_behnken/stage_spec.yaml
    stage: sweep
    factors: []
    design: {}
    response: angle_of_repose
    fixed: {}
    seed_path: seed
    base_seed: 0
    result_file: result.json
    table: doe_table.csv
    job_subdir: point_{run:03d}
    resume: true
    retry_failed: true
    max_batch_size: null
    fail_on_error: false
  help:
    app_name: ${hydra.job.name}
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: '${hydra.help.header}

      == Configuration groups ==

      Compose your configuration from those groups (group=option)


      $APP_CONFIG_GROUPS


      == Config ==

      Override anything in the config (foo.bar=value)


      $CONFIG


      ${hydra.help.footer}

      '
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
      file:
        class: logging.FileHandler
        formatter: simple
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    root:
      level: INFO
      handlers:
      - console
      - file
    disable_existing_loggers: false
  env: {}
  mode: MULTIRUN
  searchpath: []
  callbacks: {}
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra/sweeper=doe
    - hydra/launcher=local
    - hydra.launcher.n_jobs=2
    - hydra.sweep.dir=/work/main/outputs/calibrate/study_bench_a595dbf/03_box_behnken
    - hydra.sweeper.spec=/work/main/outputs/calibrate/study_bench_a595dbf/03_box_behnken/stage_spec.yaml
    - hydra.mode=MULTIRUN
    - hydra.sweep.subdir=point_026
    task:
    - experiment=cylinder_lift
    - scale=bench
    - material.leaf.poisson_ratio=0.345
    - material.leaf.shear_modulus=253000000.0
    - interaction.stem_stem.static_friction=0.45
    - interaction.stem_steel.static_friction=0.55
    - interaction.leaf_steel.static_friction=0.5
    - interaction.stem_stem.rolling_friction=0.175
    - interaction.stem_steel.rolling_friction=0.15
    - interaction.leaf_steel.rolling_friction=0.15
    - interaction.leaf_leaf.restitution=0.3
    - interaction.leaf_steel.restitution=0.3
    - interaction.stem_leaf.static_friction=0.44
    - interaction.leaf_leaf.static_friction=0.5
    - interaction.stem_leaf.rolling_friction=0.12
    - interaction.leaf_leaf.rolling_friction=0.12
    - seed=2026
  job:
    name: app
    chdir: false
    override_dirname: experiment=cylinder_lift,interaction.leaf_leaf.restitution=0.3,interaction.leaf_leaf.rolling_friction=0.12,interaction.leaf_leaf.static_friction=0.5,interaction.leaf_steel.restitution=0.3,interaction.leaf_steel.rolling_friction=0.15,interaction.leaf_steel.static_friction=0.5,interaction.stem_leaf.rolling_friction=0.12,interaction.stem_leaf.static_friction=0.44,interaction.stem_steel.rolling_friction=0.15,interaction.stem_steel.static_friction=0.55,interaction.stem_stem.rolling_friction=0.175,interaction.stem_stem.static_friction=0.45,material.leaf.poisson_ratio=0.345,material.leaf.shear_modulus=253000000.0,scale=bench,seed=2026
    id: app_26
    num: 26
    config_name: config
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys: []
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/wt_chain
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: /work/wt_chain/conf
      schema: file
      provider: main
    - path: hydra_plugins.warpdem_doe_sweeper.conf
      schema: pkg
      provider: warpdem_doe_sweeper
    - path: ''
      schema: structured
      provider: schema
    output_dir: /work/main/outputs/calibrate/study_bench_a595dbf/03_box_behnken/point_026
    choices:
      viewer: none
      device: cpu
      scale: bench
      experiment: cylinder_lift
      contact: hertz_mindlin_rolling_a
      shape@shapes.sphere: sphere
      shape@shapes.fine_leaf: fine_leaf
      shape@shapes.broken_leaf: broken_leaf
      shape@shapes.short_stem: short_stem
      shape@shapes.long_stem: long_stem
      interaction: study_mid
      material: measured
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: doe
      hydra/launcher: local
      hydra/output: default
  verbose: false
