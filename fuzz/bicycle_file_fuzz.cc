// The bicycle parameter file (model/README.md): a Whipple-Carvallo bicycle or a refusal; an
// accepted one also builds its LPV model, as `--model FILE` does.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "riderless/model/model_loader.h"
#include "riderless/model/whipple.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const riderless::model::BicycleFile f = riderless::model::ParseBicycleFile(text, "fuzz.json");
    (void)riderless::model::WhippleModel(f.parameters, f.name, "fuzz");
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
