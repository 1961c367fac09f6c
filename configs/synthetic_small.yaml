# The LSS (and MixUp3D) ablations on synthetic scenes within about an hour of one CPU core per
# run: 512x160 input (0.4x the official), 200 training frames, 30 epochs from the official
# initialisation (no ImageNet weights), HTL ramps and LSS start scaled to the 30 epochs, and a
# low score threshold for the evaluation because a model this young scores low. See
# bench/synthetic_ablation.sh.
dataset:
  batch_size: 4
  num_workers: 1
  random_flip: 0
  random_crop: 0
  mixup: 0
  eval_cls: ['Car']
model:
  input_width: 512
  input_height: 160
lr_scheduler:
  decay_list: [20]
trainer:
  max_epoch: 30
  eval_start: 10
  eval_frequency: 5
  save_frequency: 10
  threads: 1
lss:
  start_epoch: 9
htl:
  total_epochs: 30
tester:
  threshold: 0.05
