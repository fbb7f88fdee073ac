#pragma once
// Special functions shared by the delay laws and statistics (Boost.Math behind the scenes).

namespace qocsim::core {

double NormalCdf(double z);                    // P(Z <= z), Z standard normal
double NormalQuantile(double p);               // inverse of NormalCdf on (0, 1)
double GammaP(double shape, double x);         // regularized lower incomplete gamma P(a, x)
double GammaPInverse(double shape, double p);  // x with P(a, x) = p

}  // namespace qocsim::core
