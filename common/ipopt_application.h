#pragma once
// One way to make an Ipopt application for every Ipopt user of the project (the
// minimum-curvature line, the NMPC back-end), so that no `ipopt.opt` file in the working
// directory silently overrides options set in code, and nothing is printed.

#include <IpIpoptApplication.hpp>

namespace kart {

/// A quiet Ipopt application, initialised from an empty option stream (no ipopt.opt is
/// read), with `print_level` 0 and no banner. Returns null if Ipopt refuses to initialise.
Ipopt::SmartPtr<Ipopt::IpoptApplication> makeIpoptApplication();

}  // namespace kart
