#include "core/special.h"

#include <boost/math/special_functions/erf.hpp>
#include <boost/math/special_functions/gamma.hpp>
#include <cmath>

namespace qocsim::core {

double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

double NormalQuantile(double p) { return -std::sqrt(2.0) * boost::math::erfc_inv(2.0 * p); }

double GammaP(double shape, double x) { return x <= 0.0 ? 0.0 : boost::math::gamma_p(shape, x); }

double GammaPInverse(double shape, double p) { return boost::math::gamma_p_inv(shape, p); }

}  // namespace qocsim::core
