#include "invjac/servo/law.hpp"

namespace invjac {

RenderOptions servoRenderOptions() {
  RenderOptions o;
  o.continuous_filter = true;
  return o;
}

}  // namespace invjac
