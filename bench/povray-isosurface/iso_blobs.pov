// (d) Three Gaussian blobs, F = 0.5 - sum_i exp(-3 |p - c_i|^2) in [-1.2, 1.2]^3.
// lancer: iso_blobs.toml (lipschitz = 2.0, tolerance = 1e-4); the centres' z is negated here.
// max |grad F| in the box is 1.91.
#version 3.7;
#include "common.inc"
#ifndef (MAXGRAD) #declare MAXGRAD = 2.0; #end
isosurface {
  function {
    0.5 - exp(-3 * (pow(x + 0.5, 2) + pow(y + 0.3, 2) + pow(z + 0.2, 2)))
        - exp(-3 * (pow(x - 0.5, 2) + pow(y + 0.3, 2) + pow(z - 0.2, 2)))
        - exp(-3 * (x*x + pow(y - 0.4, 2) + z*z))
  }
  contained_by { box { <-1.2, -1.2, -1.2>, <1.2, 1.2, 1.2> } }
  threshold 0
  accuracy 1e-4
  max_gradient MAXGRAD
  texture { M_White }
}
