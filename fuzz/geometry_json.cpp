// geometry.json (the native acquisition description).
#include "fuzz_support.h"
#include "io/geometry_json.h"

LT_FUZZ_READER({ lt::read_geometry_json(lt::fuzz::write_input(data, size, ".json")); })
