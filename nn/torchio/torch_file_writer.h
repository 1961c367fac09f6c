// Writing torch.save's zip format (what torch >= 1.6 writes by default and torch.load reads):
// ARCHIVE/data.pkl (pickle protocol 2, tensors as _rebuild_tensor_v2 of persistent storages),
// ARCHIVE/data/<key> for every storage (stored, uncompressed), ARCHIVE/version. Dicts with
// attributes (OrderedDict._metadata) are written as collections.OrderedDict with that state,
// other dicts as plain dicts. Torch-free; the file is written atomically.
#pragma once

#include <map>
#include <string>

#include "monolss/nn/torchio/torch_file.h"

namespace monolss::torchio {

void WriteTorchFile(const std::string& path, const pickle::ValuePtr& root,
                    const std::map<std::string, TorchStorage>& storages);

}  // namespace monolss::torchio
