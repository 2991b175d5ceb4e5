// (a) The analytic unit sphere, the reference cost. lancer: sphere.toml.
#version 3.7;
#include "common.inc"
sphere { <0, 0, 0>, 1 texture { M_White } }
