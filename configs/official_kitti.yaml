# The official MonoLSS recipe (lib/kitti.yaml of the official code), which is also what
# `monolss train` uses without --config. Paths and loader settings of the official file are
# given on the command line instead (--kitti-root, --train-split, --val-split, --out).
dataset:
  batch_size: 16
  num_workers: 2
  class_merging: False
  random_flip: 0.5
  random_crop: 0.5
  scale: 0.4
  shift: 0.1
  mixup: 0.5              # MixUp3D probability (partners from the same split only)
  flip_camera: exact      # or 'official': the official SVD refit of P2 (about a pixel off)
  mixup_beta_alpha: 0     # > 0: the blend weight drawn from Beta(a, a); 0: the official 0.5
  eval_cls: ['Car']
model:
  input_width: 1280
  input_height: 384
optimizer:
  lr: 0.001
  weight_decay: 0.00001   # none on biases
  eps: 0.00000001
lr_scheduler:
  warmup: True            # cosine warm-up from warmup_init_lr over warmup_epochs
  warmup_epochs: 5
  warmup_init_lr: 0.00001
  decay_rate: 0.1
  decay_list: [240, 360, 480]   # counted after the warm-up, as the official trainer does
trainer:
  max_epoch: 600
  eval_start: 10
  eval_frequency: 10
  save_frequency: 10
  disp_frequency: 50
  accumulate: 1
  seed: 444
  threads: 0
  e0_pass: True           # the official no-grad pass before epoch 0 (HTL's first statistics)
lss:
  enabled: True
  start_epoch: -1         # -1: the paper's 0.3 x max_epoch; the official code hard-codes 100
  variant: official       # or 'paper'
  ratio_threshold: 1000
  tau: 1
htl:
  enabled: True
  stat_epochs: 5
  total_epochs: 140
tester:
  threshold: 0.2
