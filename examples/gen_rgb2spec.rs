//! Table generator and round-trip error report.
//! `cargo run --release --example gen_rgb2spec -- RES [OUT]` generates the sRGB table at resolution RES, reports the
//! round-trip errors and, if OUT is given, writes the table there (little-endian f32).
use lancer::spectrum::rgb2spec::{cell_target, generate, reflectance_to_srgb, scale_array, to_le_bytes, Rgb2Spec};

fn rng(state: &mut u64) -> f32 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
}

fn err(t: &Rgb2Spec, rgb: [f32; 3]) -> f32 {
    let back = reflectance_to_srgb(t.lookup(rgb));
    (0..3).map(|n| (back[n] - rgb[n]).abs()).fold(0.0, f32::max)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let res: usize = args.get(1).map(|s| s.parse().expect("RES")).unwrap_or(64);
    let t0 = std::time::Instant::now();
    let data = generate(res);
    println!(
        "RES {res}: generated in {:.1} s, {} bytes",
        t0.elapsed().as_secs_f64(),
        data.len() * 4
    );
    if let Some(out) = args.get(2) {
        std::fs::write(out, to_le_bytes(&data)).expect("write");
    }
    let t = Rgb2Spec::from_f32s(data);
    // Fit residual at the grid nodes themselves.
    let scale = scale_array(res);
    let mut node = [0.0f32; 2];
    for l in 0..3 {
        for k in 1..res {
            for j in 0..res {
                for i in 0..res {
                    let target = cell_target(res, &scale, l, k, j, i);
                    let back = reflectance_to_srgb(t.cell(l, k, j, i));
                    let e = (0..3).map(|n| (back[n] - target[n] as f32).abs()).fold(0.0, f32::max);
                    let inner = target.iter().all(|&v| (0.001..=0.999).contains(&v));
                    node[0] = node[0].max(e);
                    if inner {
                        node[1] = node[1].max(e);
                    }
                }
            }
        }
    }
    println!(
        "  node fit error: all {:.2e}, nodes inside [0.001,0.999]^3 {:.2e}",
        node[0], node[1]
    );
    for (lo, hi) in [(0.0f32, 1.0f32), (0.001, 0.999), (0.01, 0.99)] {
        let mut s = 7u64;
        let (mut worst, mut at) = (0.0f32, [0.0; 3]);
        for _ in 0..10_000 {
            let rgb = [0; 3].map(|_| lo + (hi - lo) * rng(&mut s));
            let e = err(&t, rgb);
            if e > worst {
                (worst, at) = (e, rgb);
            }
        }
        let n = 24;
        let (mut gworst, mut gat) = (0.0f32, [0.0; 3]);
        for a in 0..=n {
            for b in 0..=n {
                for c in 0..=n {
                    let rgb = [a, b, c].map(|v| lo + (hi - lo) * v as f32 / n as f32);
                    let e = err(&t, rgb);
                    if e > gworst {
                        (gworst, gat) = (e, rgb);
                    }
                }
            }
        }
        println!("  [{lo}, {hi}]^3: random 10k max {worst:.2e} at {at:?}; grid 25^3 max {gworst:.2e} at {gat:?}");
    }
}
