// common.inc: what every POV-Ray scene of this folder shares with its lancer twin (*.toml here):
// camera, light, floor and materials. See README.md.
//
// Coordinates: lancer is right-handed, POV-Ray left-handed (both y up). As in bench/povray/, every
// z coordinate of the .toml files is negated here (a mirror in z), so both images show the same
// picture: lancer's camera at z = +4.6 looking down -z is POV's camera at z = -4.6 looking down +z.

global_settings {
  assumed_gamma 1.0     // linear working space, like lancer (PNG output is then sRGB-encoded)
  max_trace_level 8     // lancer: [integrator] max_depth = 8 (nothing here is specular anyway)
  adc_bailout 0
  ambient_light 0       // no ambient term
}

// Lambertian diffuse only: no ambient, no highlight. POV's diffuse has no 1/pi, so the light
// carries it (as in bench/povray/cornell.pov).
#default { finish { ambient 0 emission 0 diffuse 1 brilliance 1 specular 0 phong 0 } }

// lancer: origin [0, 1.6, 4.6], target [0, -0.15, 0], up +y, fov 36 along the smaller axis.
// The image is square, so POV's horizontal `angle` is the same 36 degrees.
camera {
  perspective
  location <0, 1.6, -4.6>
  look_at  <0, -0.15, 0>
  right x
  up y
  angle 36
}

// lancer: point light at [2.5, 4.0, 3.0], intensity 30 W/sr, 1/d^2 falloff. POV-Ray 3.7 scales
// a light by 2 / (1 + (d / fade_distance)^fade_power), and not at all when fade_distance is 0
// (so `fade_distance 0` is NOT d^-2). With fade_distance D = 0.01 and fade_power 2 that is
// 2 D^2 / (D^2 + d^2), i.e. 2 D^2 / d^2 within (D/d)^2 < 1e-5 here; the colour divides the
// 2 D^2 out again. The 1/pi is lancer's Lambertian BRDF (reflectance/pi); POV's diffuse has none.
// One shadow ray per shading point, as in lancer.
#declare FadeD = 0.01;
light_source {
  <2.5, 4.0, -3.0>
  rgb 30 / pi / (2 * FadeD * FadeD)
  fade_distance FadeD fade_power 2
}

#declare M_White = texture { pigment { rgb 0.8 } }
#declare M_Floor = texture { pigment { rgb 0.5 } }

// Floor: the plane y = -1, normal +y (lancer: type = "plane", point [0,-1,0], normal [0,1,0]).
plane { y, -1 texture { M_Floor } }
