//! pbrt's LightSource and AreaLightSource → lancer lights and emission.

use super::lexer::Param;
use super::params::Ps;
use super::{Parser, R};
use crate::scene::import::relative_to;
use crate::scene::import::toml_out::{arr, matrix_step, num, string, Origin, Table};
use crate::scene::import::xform::M4;

impl Parser<'_> {
    pub(super) fn light(&mut self, kind: &str, ps: &[Param], at: &Origin) -> R<()> {
        let p = Ps::new(ps, format!("LightSource \"{kind}\""));
        let mut t = Table::new(at.clone());
        let scale = p.float("scale", 1.0)?;
        let m = self.gs.ctm;
        let pt = |p: &Ps, k: &str, d: [f64; 3]| -> [f64; 3] {
            p.nums(k)
                .filter(|(v, _)| v.len() == 3)
                .map_or(d, |(v, _)| [v[0], v[1], v[2]])
        };
        match kind {
            "point" => {
                if let Some(q) = p.get("power") {
                    self.notes.note(
                        q.origin.clone(),
                        "\"power\" is not supported: the intensity I × scale is used",
                    );
                }
                t.set("type", string("point"));
                t.set("position", arr(&m.point(pt(&p, "from", [0.0; 3]))));
                t.set("intensity", self.emission(&p, "I", scale)?);
            }
            "spot" => {
                if let Some(q) = p.get("power") {
                    self.notes.note(
                        q.origin.clone(),
                        "\"power\" is not supported: the intensity I × scale is used",
                    );
                }
                let from = pt(&p, "from", [0.0; 3]);
                let to = pt(&p, "to", [0.0, 0.0, 1.0]);
                let cone = p.float("coneangle", 30.0)?;
                let delta = p.float("conedelta", 5.0)?;
                t.set("type", string("spot"));
                t.set("position", arr(&m.point(from)));
                t.set("direction", arr(&m.vector(crate::scene::import::xform::sub(to, from))));
                t.set("intensity", self.emission(&p, "I", scale)?);
                t.set("cutoff_angle", num(cone.clamp(1e-3, 179.0)));
                t.set("falloff_start", num((cone - delta).clamp(0.0, cone.clamp(1e-3, 179.0))));
            }
            "distant" => {
                if let Some(q) = p.get("illuminance") {
                    self.notes
                        .note(q.origin.clone(), "\"illuminance\" is not supported: L × scale is used");
                }
                let from = pt(&p, "from", [0.0; 3]);
                let to = pt(&p, "to", [0.0, 0.0, 1.0]);
                t.set("type", string("directional"));
                t.set("direction", arr(&m.vector(crate::scene::import::xform::sub(to, from))));
                t.set("irradiance", self.emission(&p, "L", scale)?);
            }
            "infinite" => {
                if let Some(q) = p.get("illuminance") {
                    self.notes
                        .note(q.origin.clone(), "\"illuminance\" is not supported: L × scale is used");
                }
                // pbrt-v4 names the map "filename"; pbrt-v3 named it "mapname".
                let v4 = p.string("filename")?;
                let v3 = if v4.is_none() { p.string("mapname")? } else { None };
                if let Some((file, q)) = v4.clone().or(v3) {
                    let o = q.origin.clone();
                    let full = self.dir.join(&file);
                    // A map that cannot be read here (convert without the assets) is taken
                    // as pbrt-v4's only kind; rendering will read it, or say why not.
                    let square = match crate::image::Image::load(&full) {
                        Ok(i) => i.width == i.height,
                        Err(_) => {
                            if v4.is_some() {
                                self.notes.note(
                                    o.clone(),
                                    format!(
                                        "cannot read {file} to check its shape: it is taken as a square equal-area map"
                                    ),
                                );
                            }
                            true
                        }
                    };
                    t.set("type", string("envmap"));
                    t.set("file", string(&relative_to(&self.dir, &file, self.base.as_deref())));
                    if v4.is_some() && square {
                        // pbrt-v4's ImageInfiniteLight: Clarberg's equal-area square map.
                        t.set("mapping", string("equal_area"));
                    } else if v4.is_some() {
                        self.notes.note(
                            o.clone(),
                            "pbrt-v4 takes only square (equal-area) maps: this one is read as a pbrt-v3 latitude-longitude map",
                        );
                    }
                    // pbrt-v3 multiplies the map by "L"; pbrt-v4 refuses both (its upgrade
                    // folds a grey "L" into "scale").
                    let l = match self.colour(&p, "L", true)? {
                        None => 1.0,
                        Some(super::params::Col::Rgb([r, g, b])) if r == g && g == b => r,
                        Some(_) => {
                            self.notes.note(
                                o,
                                "a coloured \"L\" with an environment map is not supported and was ignored",
                            );
                            1.0
                        }
                    };
                    t.set("scale", num(scale * l));
                    // Both mappings are laid out in pbrt's light space (+z up, pbrt-v3's lat-long
                    // with φ from +x towards +y; pbrt-v4's equal-area with +z at the centre);
                    // lancer's local frame is that space taken by (x, y, z) → (−y, z, x), so
                    // the map's to_world is the CTM after the inverse, (a, b, c) → (c, −a, b),
                    // a mirror: pbrt's world is left-handed and is kept as it is (the camera
                    // is mirrored instead).
                    let lancer_to_pbrt = M4([
                        [0.0, 0.0, 1.0, 0.0],
                        [-1.0, 0.0, 0.0, 0.0],
                        [0.0, 1.0, 0.0, 0.0],
                        [0.0, 0.0, 0.0, 1.0],
                    ]);
                    t.set("to_world", matrix_step(&m.mul(&lancer_to_pbrt).0));
                } else {
                    t.set("type", string("constant"));
                    t.set("radiance", self.emission(&p, "L", scale)?);
                }
                p.get("portal");
            }
            k => {
                for q in ps {
                    q.used.set(true);
                }
                self.notes.note(
                    at.clone(),
                    format!("the \"{k}\" light is not supported and was skipped"),
                );
                return Ok(());
            }
        }
        p.finish(self);
        self.out.lights.push(t);
        Ok(())
    }

    pub(super) fn area_light(&mut self, kind: &str, ps: &[Param], at: &Origin) -> R<Option<(String, bool, Origin)>> {
        let p = Ps::new(ps, format!("AreaLightSource \"{kind}\""));
        if kind != "diffuse" {
            for q in ps {
                q.used.set(true);
            }
            self.notes.note(
                at.clone(),
                format!("the \"{kind}\" area light is not supported and was skipped"),
            );
            return Ok(None);
        }
        let scale = p.float("scale", 1.0)?;
        let two = p.bool("twosided", false)?;
        for k in ["power", "filename"] {
            if let Some(q) = p.get(k) {
                self.notes.note(
                    q.origin.clone(),
                    format!("\"{k}\" on an area light is not supported and was ignored"),
                );
            }
        }
        let e = self.emission(&p, "L", scale)?;
        p.finish(self);
        Ok(Some((e, two, at.clone())))
    }
}
