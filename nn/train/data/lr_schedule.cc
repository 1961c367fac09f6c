#include "monolss/nn/train/data/lr_schedule.h"

#include <cmath>

namespace monolss::train {

double LrSchedule::At(int epoch) const {
  if (warmup && epoch < warmup_epochs) {
    constexpr double kPi = 3.14159265358979323846;
    return warmup_init_lr + (lr - warmup_init_lr) * (1 - std::cos(kPi * epoch / warmup_epochs)) / 2;
  }
  // LambdaLR is stepped only after the warm-up, so its epoch is offset by the warm-up length.
  const int step_epoch = warmup ? epoch - warmup_epochs : epoch;
  double rate = lr;
  for (int d : decay_list) {
    if (step_epoch >= d) rate *= decay_rate;
  }
  return rate;
}

}  // namespace monolss::train
