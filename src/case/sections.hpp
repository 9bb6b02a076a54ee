#pragma once
// One reader per case-file section (private to the case module).

#include "case/reader.hpp"
#include "screwflow/case.hpp"

namespace screwflow::detail {

void read_dem_section(Section& s, DemOptions& out);
void read_conveyor_section(Section& s, const Geometry& g, ConveyorOptions& out);

}  // namespace screwflow::detail
