#include "common/ipopt_application.h"

#include <sstream>

namespace kart {

Ipopt::SmartPtr<Ipopt::IpoptApplication> makeIpoptApplication() {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");  // suppress the banner
  std::istringstream no_options;
  if (app->Initialize(no_options) != Ipopt::Solve_Succeeded) return nullptr;
  return app;
}

}  // namespace kart
