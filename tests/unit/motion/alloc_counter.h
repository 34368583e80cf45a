// Counts calls of the global operator new (replaced in alloc_counter.cpp) for the
// allocation-free tick test.
#pragma once

namespace krcell::testing {
long allocation_count();
}  // namespace krcell::testing
