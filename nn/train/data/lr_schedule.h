// The official learning-rate schedule (lib/helpers/scheduler_helper.py and the trainer's use of
// it): a cosine warm-up over the first epochs from init_lr to lr, then step decays whose epoch
// counter starts after the warm-up. Torch-free.
#pragma once

#include <vector>

namespace monolss::train {

struct LrSchedule {
  double lr = 1e-3;
  bool warmup = true;
  int warmup_epochs = 5;
  double warmup_init_lr = 1e-5;
  double decay_rate = 0.1;
  std::vector<int> decay_list = {240, 360, 480};

  double At(int epoch) const;  // the rate of 0-based `epoch`
};

}  // namespace monolss::train
