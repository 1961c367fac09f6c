// A pickle virtual machine for the subset of protocol 2 that torch.save writes (and a little
// more), turning PyTorch's reconstruction calls into Values: collections.OrderedDict into
// dicts (with the BUILD state kept as attributes), torch._utils._rebuild_tensor_v2 and
// _rebuild_parameter into TensorRefs; persistent ids name the storages. Malformed input throws
// monolss::Error; nothing is executed.
#pragma once

#include <functional>
#include <string>
#include <string_view>

#include "monolss/nn/torchio/pickle_value.h"

namespace monolss::torchio::pickle {

// Receives a persistent id (the tuple of BINPERSID) and returns what stands for it (for torch
// files: a kStorage Value).
using PersistentLoad = std::function<ValuePtr(const ValuePtr& pid)>;

struct Unpickled {
  ValuePtr value;
  size_t bytes_consumed = 0;  // the position after STOP
};

// `source` names the input in error messages.
Unpickled Unpickle(std::string_view data, const std::string& source,
                   const PersistentLoad& persistent_load = nullptr);

}  // namespace monolss::torchio::pickle
