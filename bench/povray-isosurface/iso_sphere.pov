// (b) The unit sphere as an isosurface, F = x^2 + y^2 + z^2 - 1 in the box [-1.2, 1.2]^3.
// lancer: iso_sphere.toml (lipschitz = 4.2, tolerance = 1e-4).
// POV's convention: inside where F < threshold (0), as in lancer.
// MAXGRAD may be set on the command line (Declare=MAXGRAD=1.5) to see what a too-low bound does.
#version 3.7;
#include "common.inc"
#ifndef (MAXGRAD) #declare MAXGRAD = 4.2; #end   // 2 * 1.2 * sqrt(3) = 4.157: the true bound
isosurface {
  function { x*x + y*y + z*z - 1 }
  contained_by { box { <-1.2, -1.2, -1.2>, <1.2, 1.2, 1.2> } }
  threshold 0
  accuracy 1e-4
  max_gradient MAXGRAD
  texture { M_White }
}
