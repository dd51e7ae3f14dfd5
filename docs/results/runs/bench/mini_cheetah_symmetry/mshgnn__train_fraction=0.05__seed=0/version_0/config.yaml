name: bench/mini_cheetah_symmetry/mshgnn__train_fraction=0.05__seed=0
seed: 0
robot: mini_cheetah
sharing: paper
dataset: folder
data:
  root: /work/cache/sim
  download: false
  simulate:
    suite: mini-cheetah-contact-bench
  augment: null
  history: 150
  normalize: window
  batch_size: 30
  eval_batch_size: 512
  num_workers: 0
  train_fraction: 0.05
  train_subset: random
  options:
    stride: 80
model:
  name: mshgnn
  hidden_channels: 128
  num_layers: 8
head:
  name: contact
optim:
  name: adam
  lr: 0.0001
  weight_decay: 0.0
trainer:
  max_epochs: 25
  accelerator: cpu
  devices: 1
  num_nodes: 1
  strategy: auto
  precision: 32-true
  deterministic: warn
  log_every_n_steps: 50
  enable_progress_bar: false
early_stopping:
  enabled: true
  monitor: val/loss
  mode: min
  patience: 10
  min_delta: 0.0
checkpoint:
  monitor: val/loss
  mode: min
  save_last: true
  every_n_steps: null
run:
  dir: /work/cache/results/full/runs
  version: null
loggers: []
callbacks: []
predict:
  split: test
  format: both
  after_fit: false
