# Overfitting a handful of real KITTI frames (the training issue's check; see
# bench/overfit_check.sh). Half the official input size, no augmentation, learning-rate decays
# late so that the weights and the BatchNorm running statistics settle before the last
# evaluation.
dataset:
  batch_size: 3
  random_flip: 0
  random_crop: 0
  mixup: 0
  eval_cls: ['Car', 'Pedestrian']
model:
  input_width: 640
  input_height: 192
lr_scheduler:
  decay_list: [150, 180]
trainer:
  max_epoch: 200
  eval_start: 25
  eval_frequency: 25
  save_frequency: 100
