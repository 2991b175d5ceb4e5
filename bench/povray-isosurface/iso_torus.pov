// (c) A torus as an isosurface, F = (sqrt(x^2 + z^2) - 0.7)^2 + y^2 - 0.25^2 in [-1.2, 1.2]^3.
// lancer: iso_torus.toml (lipschitz = 3.2, tolerance = 1e-4). max |grad F| in the box is 3.12.
#version 3.7;
#include "common.inc"
#ifndef (MAXGRAD) #declare MAXGRAD = 3.2; #end
isosurface {
  function { pow(sqrt(x*x + z*z) - 0.7, 2) + y*y - 0.0625 }
  contained_by { box { <-1.2, -1.2, -1.2>, <1.2, 1.2, 1.2> } }
  threshold 0
  accuracy 1e-4
  max_gradient MAXGRAD
  texture { M_White }
}
