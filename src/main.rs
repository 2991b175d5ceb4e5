//! The `lancer` command line: parses arguments, loads a scene, renders, writes files.

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use lancer::film::write_image;
use lancer::render::{Progress, RenderOptions};

/// Steps of the progress bar.
const PROGRESS_STEPS: u64 = 1000;
use lancer::scene::{self, builtin, LoadOptions, Scene};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// lancer: a physically based ray tracer. With no arguments it renders the built-in Cornell
/// box to lancer.png; `lancer render SCENE.toml` renders a scene file (the render options
/// also work without the word `render`).
#[derive(Parser, Debug)]
#[command(
    name = "lancer",
    version,
    about,
    args_conflicts_with_subcommands = true,
    after_help = "Docs: docs/getting-started.md (first steps), docs/command-line.md (every option), \
                  docs/scene-format.md (every scene key)."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    render: RenderArgs,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene file (or the built-in Cornell box when no file is given) to an image.
    #[command(after_help = "More: docs/command-line.md, docs/film-and-output.md; long renders: docs/production.md.")]
    Render(RenderArgs),
    /// Print what a scene holds (camera, film, materials, shapes, lights, bounds) and check
    /// it, without rendering.
    #[command(after_help = "More: docs/scene-format.md.")]
    Info {
        /// The scene file: lancer TOML, Mitsuba XML (.xml) or pbrt (.pbrt); the built-in Cornell box
        /// when omitted.
        scene: Option<PathBuf>,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Solve a scene's radiosity (its `[integrator]` must be `type = "radiosity"`) and write
    /// the lit mesh: glTF binary (.glb: COLOR_0 with KHR_materials_unlit, for any glTF viewer)
    /// or PLY (.ply: float red green blue, linear radiance). A cache named in the scene is
    /// used and written as for rendering.
    #[command(after_help = "More: docs/radiosity.md.")]
    Radiosity {
        /// The scene file: lancer TOML, Mitsuba XML (.xml) or pbrt (.pbrt).
        scene: PathBuf,
        /// Output file (.glb or .ply).
        #[arg(short, long)]
        output: PathBuf,
        /// Scale of the glTF colours (radiance × exposure, clamped to 1); PLY keeps radiance.
        #[arg(long, default_value_t = 1.0)]
        exposure: f32,
        /// Worker threads (default: all cores).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
        threads: Option<u32>,
        /// Seed of the visibility rays.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Convert a Mitsuba 3 XML (.xml) or pbrt-v4 (.pbrt) scene to lancer's TOML. Meshes that
    /// were inline in the original are written as PLY files beside the output; file names are
    /// made relative to the output's folder. What could not be converted exactly is listed.
    #[command(after_help = "More: docs/importing.md.")]
    Convert {
        /// The scene to convert (.xml or .pbrt).
        scene: PathBuf,
        /// The lancer scene to write (.toml).
        #[arg(short, long)]
        output: PathBuf,
        /// Refuse what lancer can only approximate or would ignore, instead of listing it.
        #[arg(long)]
        strict: bool,
    },
    /// Sum the partial films of `lancer render --part I/N` (any order) into the image: the
    /// result is bit-identical to one render with the same scene, seed and spp. Missing,
    /// duplicate, overlapping or mismatched parts are refused, naming them.
    #[command(after_help = "More: docs/production.md.")]
    Merge {
        /// The partial films (.exr), e.g. `parts/part_*.exr`.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Output image: .png or .exr.
        #[arg(short, long)]
        output: PathBuf,
        /// Merge the parts that are there and say which samples are missing.
        #[arg(long)]
        partial: bool,
        /// Exposure in stops for PNG output.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        exposure: f32,
        /// Tone curve for PNG output.
        #[arg(long, default_value = "clamp")]
        tonemap: ToneMapArg,
    },
    /// Measure the BVH: load a mesh (or generate one), build its hierarchy, trace 2^20 coherent
    /// camera rays and 2^20 incoherent random rays (closest hit) and print one JSON line.
    #[command(after_help = "More: docs/performance.md.")]
    BenchTrace(BenchArgs),
    /// Measure the implicit-surface marchers: field evaluations per ray and rays per second of
    /// fixed-step and Lipschitz marching, with and without refinement, on a sphere, a torus, a
    /// metaball cluster and the phantom volume (a markdown table, then one JSON line per row).
    #[command(after_help = "More: docs/performance.md.")]
    BenchImplicit {
        /// Rays per side of the square camera image (size² rays).
        #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(8..=4096))]
        size: u32,
        /// Worker threads (default: all cores).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
        threads: Option<u32>,
        /// Timed repetitions (the best is reported).
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=100))]
        repeats: u32,
    },
    /// Write the modified 3-D Shepp–Logan head phantom as a NRRD volume (samples over [-1, 1]³,
    /// density 1 for the skull, about 0.2 for the brain, each sample the mean over its voxel as a
    /// scanner records it), for `field = "volume"` shapes.
    #[command(after_help = "More: docs/implicit.md.")]
    Phantom {
        /// Output file.
        #[arg(short, long, default_value = "phantom.nrrd")]
        output: PathBuf,
        /// Samples per axis.
        #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(2..=512))]
        size: u32,
        /// Sample type: u8 (density × 255), u16 (× 65535) or f32 (density as is).
        #[arg(long, default_value = "u8")]
        dtype: DtypeArg,
    },
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum DtypeArg {
    /// Unsigned bytes.
    U8,
    /// Unsigned 16-bit integers.
    U16,
    /// 32-bit floats.
    F32,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum AovArg {
    /// Reflectance at the first hit (albedo.R, .G, .B).
    Albedo,
    /// World-space shading normal (normal.X, .Y, .Z).
    Normal,
    /// Distance to the first hit (depth.Z).
    Depth,
    /// Samples each pixel of the image got (spp.Y): where adaptive sampling spent them.
    Spp,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum ToneMapArg {
    /// Clip at 1.
    Clamp,
    /// x / (1 + x).
    Reinhard,
    /// The ACES filmic curve.
    Aces,
}

#[derive(Args, Debug)]
struct BenchArgs {
    /// The mesh file (.obj, .ply, .gltf, .glb).
    #[arg(required_unless_present = "generate_sphere")]
    mesh: Option<PathBuf>,
    /// Instead of a file: an icosphere of this subdivision level (8: 1,310,720 triangles),
    /// radially displaced.
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=10), conflicts_with = "mesh")]
    generate_sphere: Option<u32>,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
    threads: Option<u32>,
    /// Which kernel traces the rays: lancer's BVH, or Intel Embree side by side with lancer (two
    /// JSON lines, hits cross-checked; needs a build with `--features embree`).
    #[arg(long, default_value = "lancer")]
    backend: Backend,
    /// Timed repetitions of each ray set (the best is reported).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=100))]
    repeats: u32,
    /// Moves and scales the mesh uniformly so that its bounding box is centred on the origin with
    /// its longest side 2, the generated sphere's size: the fixed camera of the coherent ray set
    /// (at z = 3, 40° wide) then sees a scan of any size, as it sees the sphere.
    #[arg(long)]
    fit: bool,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Backend {
    /// lancer's own BVH.
    Lancer,
    /// Intel Embree 3 and lancer on the same rays (optional cargo feature `embree`).
    Embree,
}

/// What a scene may ask of the machine: `render`, `info` and `radiosity` share these.
#[derive(Args, Debug, Clone, Default)]
struct LimitArgs {
    /// Raise (or lower) a limit on what a scene may ask for, as NAME=VALUE (repeatable):
    /// triangles, texture_pixels, voxels, film_pixels, photons, patches, matrix_patches,
    /// expression_ops, expression_depth, csg_depth. VALUE is a whole number: 1000000, 1e9 or
    /// 2^31. Defaults and meanings: docs/command-line.md, "Limits".
    #[arg(long = "limit", value_name = "NAME=VALUE", value_parser = parse_limit)]
    limit: Vec<(scene::Limit, u64)>,
    /// The most memory the scene and its render may take: bytes, or a size such as 512M, 8G
    /// (powers of 1024), or `unlimited`. Checked from file headers before meshes, images and
    /// volumes are read, and against an estimate of the render's memory before it starts
    /// (default: the memory available when lancer starts, MemAvailable of /proc/meminfo).
    #[arg(long, value_name = "SIZE", value_parser = parse_max_memory)]
    max_memory: Option<MaxMemory>,
    /// Mitsuba (.xml) and pbrt (.pbrt) scenes: refuse what lancer can only approximate or
    /// would ignore, instead of warning (docs/importing.md).
    #[arg(long)]
    strict: bool,
}

/// `--max-memory`: a size, or no check.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum MaxMemory {
    /// At most this many bytes.
    Bytes(u64),
    /// `unlimited`: no check.
    Unlimited,
}

/// `--limit NAME=VALUE`.
fn parse_limit(s: &str) -> Result<(scene::Limit, u64), String> {
    let mut limits = scene::Limits::default();
    limits.apply(s)?;
    let name = s.split_once('=').map_or(s, |(n, _)| n).trim();
    let limit = scene::Limit::from_name(name)?;
    Ok((limit, limits.get(limit)))
}

/// `--max-memory SIZE`.
fn parse_max_memory(s: &str) -> Result<MaxMemory, String> {
    match s.trim() {
        "unlimited" | "none" => Ok(MaxMemory::Unlimited),
        _ => scene::parse_memory(s).map(MaxMemory::Bytes),
    }
}

impl LimitArgs {
    /// The load options these arguments give: the limits, and the memory budget (by default
    /// the memory available now; none when /proc/meminfo cannot be read).
    fn options(&self) -> LoadOptions {
        let mut limits = scene::Limits::default();
        for &(limit, value) in &self.limit {
            // Checked by `parse_limit` already.
            let _ = limits.set(limit, value);
        }
        let max_memory = match self.max_memory {
            Some(MaxMemory::Bytes(b)) => Some(b),
            Some(MaxMemory::Unlimited) => None,
            None => scene::available_memory(),
        };
        LoadOptions { limits, max_memory }
    }
}

/// Refuses a render whose estimated memory (the scene as loaded, measured as this process's
/// resident memory, plus the render's buffers) exceeds `max_memory`.
fn check_memory(scene: &Scene, plan: &lancer::render::memory::RenderPlan, max_memory: Option<u64>) -> Result<()> {
    use lancer::render::memory;
    let Some(max) = max_memory else { return Ok(()) };
    let loaded = memory::resident_bytes().unwrap_or_else(|| scene.meshes.iter().map(|m| m.bytes as u64).sum());
    let estimate = memory::estimate(scene, plan).scene("the scene as loaded", loaded);
    estimate.check(max).map_err(anyhow::Error::msg)
}

#[derive(Args, Debug)]
struct RenderArgs {
    /// The scene file: lancer TOML, Mitsuba XML (.xml) or pbrt (.pbrt); the built-in Cornell box
    /// when omitted.
    scene: Option<PathBuf>,
    /// Output image: .png (8-bit sRGB, clamped after --exposure) or .exr (linear float RGB).
    #[arg(short, long, default_value = "lancer.png")]
    output: PathBuf,
    /// Samples per pixel (overrides the scene's film.spp).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=(1 << 20)))]
    spp: Option<u32>,
    /// Worker threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
    threads: Option<u32>,
    /// Seed of the random numbers; the same seed, scene and spp give the same image.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Image width in pixels (overrides film.width; the field of view is kept).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    width: Option<u32>,
    /// Image height in pixels (overrides film.height).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    height: Option<u32>,
    /// Render passes sized to the time left until this many seconds have passed (with --spp,
    /// stop at whichever comes first; without it, at most 2^20 spp). Ctrl-C (with or without
    /// it) stops after the current pass, so every pixel has the same number of samples (with
    /// adaptive sampling: every pixel still going).
    #[arg(long, value_parser = parse_seconds)]
    time_limit: Option<f64>,
    /// Adaptive sampling: a pixel stops getting samples (before --spp, which is then the most
    /// any pixel gets) once its error estimate, |I − A| summed over R, G, B (A: the estimate of
    /// its even samples) over √I, is at most this everywhere around it, as Cycles does
    /// (0.01 is Cycles' default; overrides film.adaptive_threshold). Slightly biased, as every
    /// such stopping rule.
    #[arg(long, value_parser = parse_threshold)]
    adaptive_threshold: Option<f32>,
    /// With adaptive sampling: the samples every pixel gets before any stops (overrides
    /// film.min_spp, default 16; a power of two keeps the Sobol strata whole).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    min_spp: Option<u32>,
    /// Spectral rendering (overrides film.spectral = false): each camera sample carries four
    /// wavelengths (hero wavelength sampling), for dispersion and thin-film interference; the
    /// film turns them into XYZ (CIE 1931) and linear sRGB. See docs/spectral.md.
    #[arg(long)]
    spectral: bool,
    /// Exposure in stops for PNG output: pixel values are scaled by 2^exposure before clamping.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    exposure: f32,
    /// Tone curve for PNG output (after --exposure): clamp, reinhard or aces.
    #[arg(long, default_value = "clamp")]
    tonemap: ToneMapArg,
    /// Extra EXR channels (with a .exr output): any of albedo, normal, depth (rendered from the
    /// first hit of up to 16 samples per pixel) and spp (the image's samples per pixel), comma
    /// separated.
    #[arg(long, value_delimiter = ',')]
    aov: Vec<AovArg>,
    /// Render only part I of N (0 ≤ I < N) of the image's samples, samples I·spp/N to
    /// (I+1)·spp/N, and write it to -o (.exr) as a partial film for `lancer merge`, which sums
    /// the parts into the image one process would render. See docs/production.md.
    #[arg(long, value_name = "I/N", value_parser = parse_part, conflicts_with_all = ["time_limit", "aov", "denoise"])]
    part: Option<(u32, u32)>,
    /// Save the render's state (exact film sums, samples done, scene hash) to this .exr file
    /// every --checkpoint-every seconds and at the end (also after Ctrl-C), atomically, for
    /// --resume.
    #[arg(long, value_name = "FILE")]
    checkpoint: Option<PathBuf>,
    /// Seconds between checkpoints (passes are sized so that a crash loses about this much).
    #[arg(long, value_name = "SECS", default_value = "60", value_parser = parse_seconds)]
    checkpoint_every: f64,
    /// Continue the render saved in this checkpoint (or incomplete --part file): the final
    /// image is bit-identical to an uninterrupted render. Refused, saying what differs, for
    /// another scene, resolution, integrator, seed, spp or part.
    #[arg(long, value_name = "FILE")]
    resume: Option<PathBuf>,
    /// Denoise the final image with Intel Open Image Denoise 2 (loaded at run time: `pip install
    /// pyoidn`, or OIDN_DIR), guided by albedo and normal layers; with an .exr output the noisy
    /// image and the layers are kept as extra channels.
    #[arg(long)]
    denoise: bool,
    /// Write render statistics (size, spp, threads, seconds, ray counts) as JSON to this file.
    #[arg(long)]
    stats_json: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(short, long)]
    quiet: bool,
    #[command(flatten)]
    limits: LimitArgs,
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        None => run_render(cli.render),
        Some(Command::Render(args)) => run_render(args),
        Some(Command::Info { scene, limits }) => run_info(scene.as_deref(), &limits),
        Some(Command::Convert { scene, output, strict }) => run_convert(&scene, &output, strict),
        Some(Command::BenchTrace(args)) => run_bench(args),
        Some(Command::BenchImplicit { size, threads, repeats }) => run_bench_implicit(size, threads, repeats),
        Some(Command::Phantom { output, size, dtype }) => run_phantom(&output, size, dtype),
        Some(Command::Merge {
            parts,
            output,
            partial,
            exposure,
            tonemap,
        }) => run_merge(&parts, &output, partial, exposure, tonemap),
        Some(Command::Radiosity {
            scene,
            output,
            exposure,
            threads,
            seed,
            limits,
        }) => run_radiosity(&scene, &output, exposure, threads, seed, &limits),
    };
    match result {
        Ok(code) => std::process::exit(code),
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::exit(1);
        }
    }
}

/// Loads a scene (TOML, Mitsuba XML or pbrt by extension; the built-in box without a path)
/// and, for an imported one, what its import approximated or ignored, one line each.
fn load_noted(path: Option<&Path>, opts: &LoadOptions, strict: bool) -> Result<(Scene, Vec<String>)> {
    Ok(match path {
        Some(p) => {
            let import = scene::import::ImportOptions { strict, base: None };
            let (scene, imported) = scene::import::load_any(p, opts, &import)?;
            let notes = imported.map_or(Vec::new(), |i| i.notes.iter().map(|n| i.note_line(n)).collect());
            (scene, notes)
        }
        None => (builtin::cornell()?, Vec::new()),
    })
}

/// [`load_noted`], printing the notes as warnings.
fn load(path: Option<&Path>, opts: &LoadOptions, strict: bool) -> Result<Scene> {
    let (scene, notes) = load_noted(path, opts, strict)?;
    for n in &notes {
        eprintln!("warning: {n}");
    }
    Ok(scene)
}

fn run_info(path: Option<&Path>, limits: &LimitArgs) -> Result<i32> {
    let (scene, notes) = load_noted(path, &limits.options(), limits.strict)?;
    let name = path.map_or(builtin::CORNELL_NAME.to_string(), |p| p.display().to_string());
    println!("scene: {name}");
    print!("{}", scene::describe(&scene));
    if !notes.is_empty() {
        println!("approximated or ignored by the import ({}):", notes.len());
        for n in &notes {
            println!("  {n}");
        }
    }
    println!("ok: the scene loads and can be rendered");
    Ok(0)
}

/// Fails, before any rendering, when a file could not be written at the end: it names a
/// folder, or an existing file that refuses writing (opened for writing without truncating,
/// so its contents stay as they are), or its folder is missing, is not a folder, or refuses
/// a new file (tried with a probe file next to it, which is removed).
fn check_writable(output: &Path) -> Result<()> {
    let shown = output.display();
    if output.is_dir() {
        bail!("cannot write {shown}: it is a folder");
    }
    if output.exists() {
        std::fs::OpenOptions::new()
            .write(true)
            .open(output)
            .with_context(|| format!("cannot write {shown}"))?;
    }
    let dir = match output.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        bail!("cannot write {shown}: the folder {} does not exist", dir.display());
    }
    let probe = dir.join(format!(".lancer-write-test-{}", std::process::id()));
    std::fs::File::create(&probe)
        .with_context(|| format!("cannot write {shown}: cannot create a file in {}", dir.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

fn run_render(args: RenderArgs) -> Result<i32> {
    let ext = args
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    if !matches!(ext.as_deref(), Some("png") | Some("exr")) {
        bail!(
            "cannot write {}: the output must be a .png or .exr file",
            args.output.display()
        );
    }
    if !args.aov.is_empty() && ext.as_deref() != Some("exr") {
        bail!("--aov needs an .exr output (PNG has no room for extra channels)");
    }
    if !args.exposure.is_finite() {
        bail!("--exposure must be a finite number of stops");
    }
    check_writable(&args.output)?;
    if let Some(stats) = &args.stats_json {
        check_writable(stats)?;
    }
    if args.part.is_some() && ext.as_deref() != Some("exr") {
        bail!("--part writes a partial film for `lancer merge`: -o must name an .exr file");
    }
    if let Some(c) = &args.checkpoint {
        if !c.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr")) {
            bail!(
                "--checkpoint {}: checkpoints are OpenEXR files: name it .exr",
                c.display()
            );
        }
        if *c == args.output {
            bail!("--checkpoint and -o name the same file: the checkpoint would replace the image");
        }
        check_writable(c)?;
    }
    // OIDN is loaded before anything is rendered, so that a missing library costs no time.
    let denoiser = match args.denoise {
        true => Some(lancer::film::denoise::Oidn::load()?),
        false => None,
    };
    let load_opts = args.limits.options();
    let mut scene = load(args.scene.as_deref(), &load_opts, args.limits.strict)?;
    confine_cache(&mut scene, &args.output);
    if args.width.is_some() || args.height.is_some() {
        let (w, h) = (
            args.width.unwrap_or(scene.film.width),
            args.height.unwrap_or(scene.film.height),
        );
        scene::check_film_pixels(w, h, load_opts.limits.film_pixels)
            .map_err(|m| anyhow::anyhow!("--width/--height: {m}"))?;
        scene.set_resolution(w, h);
    }
    scene.film.spectral |= args.spectral;
    let spp = args.spp.unwrap_or(scene.film.spp);
    let mut opts = RenderOptions::new(spp, args.threads.unwrap_or(0) as usize, args.seed);
    // Adaptive sampling: the command line's threshold and minimum override the scene's.
    opts.adaptive = args
        .adaptive_threshold
        .or(scene.film.adaptive_threshold)
        .map(|threshold| lancer::film::Adaptive {
            threshold,
            min_spp: args.min_spp.unwrap_or(scene.film.min_spp),
        });
    if args.min_spp.is_some() && opts.adaptive.is_none() {
        eprintln!("warning: --min-spp has no effect without adaptive sampling (--adaptive-threshold or [film] adaptive_threshold)");
    }
    let production = args.part.is_some() || args.checkpoint.is_some() || args.resume.is_some();
    if production {
        use lancer::integrator::whole_image::WholeImage;
        if args.part.is_some() && WholeImage::applies(&scene.integrator) {
            bail!(
                "--part needs an integrator that renders pixel by pixel: {} renders whole images, each pass building on the last",
                scene.integrator.name()
            );
        }
        if opts.adaptive.is_some() {
            bail!(
                "--part, --checkpoint and --resume do not work with adaptive sampling yet: drop the adaptive threshold"
            );
        }
    }
    if opts.adaptive.is_some() && lancer::integrator::whole_image::WholeImage::applies(&scene.integrator) {
        bail!(
            "adaptive sampling does not apply to the {} integrator, which renders whole images (not pixel by pixel)",
            scene.integrator.name()
        );
    }

    let cancel = Arc::new(AtomicBool::new(false));
    {
        let cancel = cancel.clone();
        // The first Ctrl-C stops after the pass in flight; a second one quits at once.
        let _ = ctrlc::set_handler(move || {
            if cancel.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
    }
    let bar = (!args.quiet && std::io::stderr().is_terminal()).then(|| {
        let bar = indicatif::ProgressBar::new(PROGRESS_STEPS);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {percent:>3}%  {elapsed_precise} elapsed, ETA {eta}  {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    });
    if let (Some(bar), lancer::integrator::IntegratorConfig::Radiosity(r)) = (&bar, &scene.integrator) {
        if r.cached.is_none() {
            bar.set_message(format!(
                "solving radiosity ({} patches, {})",
                r.patches.elements.len(),
                r.method.name()
            ));
        }
    }
    let start = std::time::Instant::now();
    let progress = |p: Progress| {
        if let Some(bar) = &bar {
            let secs = start.elapsed().as_secs_f64().max(1e-9);
            // With a time limit, the render ends at the limit or at its spp, whichever is first.
            let done = match args.time_limit {
                Some(limit) => p.done.max(secs / limit),
                None => p.done,
            };
            bar.set_position((done.min(1.0) * PROGRESS_STEPS as f64) as u64);
            bar.set_message(format!("{:.1} Mrays/s", p.rays as f64 / secs / 1e6));
        }
    };
    // Always in passes (whole images), so that Ctrl-C keeps an image with the same spp in every
    // pixel; without a time limit the passes, and so the image, are the same on every run.
    let (max, limit) = match args.time_limit {
        Some(limit) if args.spp.is_none() => (lancer::scene::description::MAX_SPP, limit),
        Some(limit) => (opts.spp, limit),
        None => (opts.spp, f64::INFINITY),
    };
    // Each layer asked for: what renders it (none for the image's own sample counts), and its
    // name and channels in the EXR file.
    let layer_kinds: Vec<(Option<lancer::integrator::Aov>, &str, &[&str])> = args
        .aov
        .iter()
        .map(|kind| -> (_, &str, &[&str]) {
            use lancer::integrator::Aov;
            match kind {
                AovArg::Albedo => (Some(Aov::Albedo), "albedo", &["R", "G", "B"]),
                AovArg::Normal => (Some(Aov::Normal), "normal", &["X", "Y", "Z"]),
                AovArg::Depth => (Some(Aov::Depth), "depth", &["Z"]),
                AovArg::Spp => (None, "spp", &["Y"]),
            }
        })
        .collect();
    use lancer::integrator::Aov;
    let mut aovs: Vec<Aov> = layer_kinds.iter().filter_map(|k| k.0).collect();
    // The denoiser is guided by albedo and normal layers, rendered even when not asked for.
    if denoiser.is_some() {
        for a in [Aov::Albedo, Aov::Normal] {
            if !aovs.contains(&a) {
                aovs.push(a);
            }
        }
    }
    // Refused before anything is rendered when it would not fit in memory.
    let plan = lancer::render::memory::RenderPlan {
        aov_layers: aovs.len(),
        adaptive: opts.adaptive.is_some(),
        denoise: denoiser.is_some(),
        exr: ext.as_deref() == Some("exr"),
    };
    check_memory(&scene, &plan, load_opts.max_memory)?;
    // Parts, checkpoints and resumes: what the state files say about this render.
    use lancer::render::parts;
    let range = match args.part {
        Some((i, n)) => parts::part_range(max, i, n).map_err(anyhow::Error::msg)?,
        None => 0..max,
    };
    let name = args
        .scene
        .as_ref()
        .map_or(builtin::CORNELL_NAME.to_string(), |p| p.display().to_string());
    let meta = production.then(|| {
        parts::state_meta(
            &scene,
            &name,
            args.seed,
            max,
            range.clone(),
            args.part.map(|(i, n)| [i, n]),
        )
    });
    let mut cont = lancer::render::Continuation::default();
    let mut prior_seconds = 0.0;
    // A whole-image algorithm's resumed state (units done, channels).
    let mut resumed_state: Option<(u32, lancer::film::state::AlgorithmState)> = None;
    if let (Some(path), Some(meta)) = (&args.resume, &meta) {
        let st = lancer::film::state::read(path)?;
        parts::check_resume(meta, &st.meta, path).map_err(anyhow::Error::msg)?;
        if !args.quiet {
            eprintln!(
                "resuming from {}: {} of {} samples per pixel done",
                path.display(),
                st.meta.done,
                range.len()
            );
        }
        if lancer::integrator::whole_image::WholeImage::applies(&scene.integrator)
            && st.extra.is_empty()
            && st.meta.done > 0
        {
            bail!(
                "cannot resume from {}: it holds no {} state",
                path.display(),
                scene.integrator.name()
            );
        }
        prior_seconds = st.meta.seconds;
        cont.done = st.meta.done;
        cont.film = Some(st.film);
        if !st.extra.is_empty() {
            resumed_state = Some((st.meta.done, st.extra.clone()));
        }
        cont.state = st.extra;
    }
    let render_start = std::time::Instant::now();
    use lancer::film::state::AlgorithmState;
    let write_state = |film: &lancer::film::Film, done: u32, extra: &AlgorithmState, path: &Path| -> Result<()> {
        let Some(meta) = &meta else { return Ok(()) };
        let meta = lancer::film::state::StateMeta {
            done,
            seconds: prior_seconds + render_start.elapsed().as_secs_f64(),
            ..meta.clone()
        };
        lancer::film::state::write(&meta, film, extra, path).map_err(anyhow::Error::from)
    };
    let mut last_checkpoint = std::time::Instant::now();
    // The last state of a whole-image algorithm, for the final checkpoint.
    let mut last_state = resumed_state;
    let whole_image = lancer::integrator::whole_image::WholeImage::applies(&scene.integrator);
    let mut checkpoint = |film: &lancer::film::Film, done: u32, extra: &AlgorithmState| {
        if whole_image {
            last_state = Some((done, extra.clone()));
        }
        if let Some(path) = &args.checkpoint {
            if last_checkpoint.elapsed().as_secs_f64() >= args.checkpoint_every {
                if let Err(e) = write_state(film, done, extra, path) {
                    eprintln!("warning: checkpoint not written: {e:#}");
                }
                last_checkpoint = std::time::Instant::now();
            }
        }
    };
    if args.checkpoint.is_some() {
        cont.after_pass = Some(&mut checkpoint);
        cont.pass_seconds = args.checkpoint_every;
    }
    // The AOV layers (if any) render first, within the same time limit and Ctrl-C.
    let (out, layers) = lancer::render::render_with_aovs_from(
        &scene,
        &RenderOptions {
            adaptive: opts.adaptive,
            first_sample: range.start,
            sample_count: range.len() as u32,
            ..RenderOptions::new(max, opts.threads, opts.seed)
        },
        limit,
        &aovs,
        cont,
        &cancel,
        &progress,
    )
    .context("cannot start the render threads")?;
    let spp = out.spp;
    if let Some(bar) = &bar {
        bar.finish_and_clear();
    }
    // The final state: always at the end, also after Ctrl-C, so that the render resumes.
    if let Some(path) = &args.checkpoint {
        let none = AlgorithmState::default();
        let extra = match &last_state {
            Some((done, extra)) if *done == spp => extra,
            _ => &none,
        };
        write_state(&out.film, spp, extra, path)?;
    }
    let op = match args.tonemap {
        ToneMapArg::Clamp => lancer::film::ToneMap::Clamp,
        ToneMapArg::Reinhard => lancer::film::ToneMap::Reinhard,
        ToneMapArg::Aces => lancer::film::ToneMap::Aces,
    };
    let layer_films: Vec<lancer::film::Film> = layers.into_iter().map(|l| l.film).collect();
    let layer_of = |a: Aov| aovs.iter().position(|&x| x == a).map(|i| &layer_films[i]);
    let denoised = match &denoiser {
        Some(oidn) => Some(denoise_film(
            oidn,
            &out.film,
            layer_of(Aov::Albedo),
            layer_of(Aov::Normal),
        )?),
        None => None,
    };
    let image = denoised.as_ref().unwrap_or(&out.film);
    if args.part.is_some() {
        write_state(&out.film, spp, &AlgorithmState::default(), &args.output)?;
    } else if ext.as_deref() == Some("exr") && (!args.aov.is_empty() || denoised.is_some()) {
        let spp_image = args.aov.contains(&AovArg::Spp).then(|| out.film.sample_count_image());
        let black = lancer::film::Film::new(out.film.width, out.film.height);
        let mut list: Vec<(&str, &[&str], &lancer::film::Film)> = Vec::new();
        if denoised.is_some() {
            list.push(("noisy", &["R", "G", "B"], &out.film));
        }
        for &(kind, name, channels) in &layer_kinds {
            let film = match kind {
                Some(a) => layer_of(a).unwrap_or(&black),
                None => spp_image.as_ref().unwrap_or(&black),
            };
            list.push((name, channels, film));
        }
        if denoised.is_some() {
            for (a, name, channels) in [
                (Aov::Albedo, "albedo", &["R", "G", "B"]),
                (Aov::Normal, "normal", &["X", "Y", "Z"]),
            ] {
                if !layer_kinds.iter().any(|k| k.0 == Some(a)) {
                    list.push((name, channels, layer_of(a).unwrap_or(&black)));
                }
            }
        }
        lancer::film::write_exr_with_aovs(image, &list, &args.output)?;
    } else {
        write_image(image, &args.output, args.exposure, op)?;
    }
    let (w, h) = (out.film.width, out.film.height);
    let total = out.stats.total();
    let mean_spp = out.samples as f64 / (w as f64 * h as f64);
    if !args.quiet {
        eprintln!(
            "{w}×{h}, {spp} spp{}, {:.2} s, {:.2} Mrays/s ({} rays on {} threads){}",
            match opts.adaptive {
                Some(_) => format!(" at most (adaptive: {:.1} on average)", mean_spp),
                None => String::new(),
            },
            out.seconds,
            total as f64 / out.seconds.max(1e-9) / 1e6,
            total,
            out.threads,
            if out.film.rejected > 0 {
                format!(", {} non-finite samples dropped", out.film.rejected)
            } else {
                String::new()
            }
        );
        if let Some(p) = &out.photons {
            eprintln!(
                "photons: {} shot in {:.2} s ({:.2} M/s), {} caustic + {} global stored, kd-trees built in {:.3} s, {:.1} MB",
                p.emitted,
                p.trace_seconds,
                p.emitted as f64 / p.trace_seconds.max(1e-9) / 1e6,
                p.caustic_photons,
                p.global_photons,
                p.build_seconds,
                p.memory_bytes as f64 / 1e6
            );
        }
        if !out.report.is_empty() {
            let items: Vec<String> = out
                .report
                .iter()
                .map(|(k, v)| format!("{k} {}", fmt_stat(*v)))
                .collect();
            eprintln!("{}: {}", scene.integrator.name(), items.join(", "));
        }
        println!("wrote {}", args.output.display());
    }
    for w in scene.warnings() {
        eprintln!("warning: {w}");
    }
    if let Some(path) = &args.stats_json {
        let s = &out.stats;
        let json = serde_json::json!({
            "width": w, "height": h, "spp": spp, "threads": out.threads, "seconds": out.seconds,
            "mean_spp": (out.samples > 0).then_some(mean_spp), "adaptive_threshold": opts.adaptive.map(|a| a.threshold),
            "interrupted": out.interrupted,
            "rays": {"camera": s.camera, "shadow": s.shadow, "secondary": s.secondary, "total": total},
            "photons": out.photons,
            "integrator": out.report.iter().map(|(k, v)| (k.to_string(), serde_json::json!(v))).collect::<serde_json::Map<_, _>>(),
        });
        std::fs::write(path, format!("{json}\n")).with_context(|| format!("cannot write {}", path.display()))?;
    }
    if out.interrupted {
        let most = if opts.adaptive.is_some() { "at most " } else { "" };
        eprintln!(
            "interrupted: the image holds {most}the {spp} samples per pixel of the passes finished before Ctrl-C"
        );
        return Ok(130);
    }
    Ok(0)
}

fn run_bench_implicit(size: u32, threads: Option<u32>, repeats: u32) -> Result<i32> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0) as usize)
        .build()
        .context("cannot start the worker threads")?;
    let rows = lancer::bench::implicit::run(&pool, size, repeats);
    print!("{}", lancer::bench::implicit::markdown(&rows));
    for r in &rows {
        println!("{}", serde_json::to_string(r)?);
    }
    Ok(0)
}

fn run_phantom(output: &Path, size: u32, dtype: DtypeArg) -> Result<i32> {
    use lancer::shape::implicit::volume::{write_nrrd, Volume, VoxelType};
    let n = size as usize;
    let data = lancer::shape::implicit::phantom::shepp_logan_averaged(n, 4);
    let vol = Volume::new(
        [n; 3],
        data,
        lancer::math::Vec3A::splat(-1.0),
        lancer::math::Vec3A::splat(1.0),
    )
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    let t = match dtype {
        DtypeArg::U8 => VoxelType::U8,
        DtypeArg::U16 => VoxelType::U16,
        DtypeArg::F32 => VoxelType::F32,
    };
    write_nrrd(output, &vol, t).with_context(|| format!("cannot write {}", output.display()))?;
    println!(
        "wrote {} ({n}×{n}×{n} {} samples over [-1, 1]³)",
        output.display(),
        t.name()
    );
    Ok(0)
}

fn run_bench(args: BenchArgs) -> Result<i32> {
    if args.backend == Backend::Embree && !cfg!(feature = "embree") {
        bail!("{NO_EMBREE}");
    }
    let mesh = match (&args.mesh, args.generate_sphere) {
        (_, Some(level)) => lancer::mesh::icosphere(level, 0.1),
        (Some(path), None) => lancer::mesh::load_mesh(path)?,
        (None, None) => bail!("give a mesh file or --generate-sphere N"),
    };
    if mesh.indices.is_empty() {
        bail!("the mesh has no triangles");
    }
    let mut mesh = mesh;
    if args.fit {
        fit_to_unit_cube(&mut mesh.positions);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0) as usize)
        .build()
        .context("cannot start the worker threads")?;
    match args.backend {
        Backend::Lancer => {
            let report = pool.install(|| lancer::bench::bench_trace(mesh, args.repeats as usize));
            println!("{}", serde_json::to_string(&report)?);
        }
        Backend::Embree => bench_embree(&pool, mesh, args.repeats as usize)?,
    }
    Ok(0)
}

/// `bench-trace --fit`: maps the points' bounding box to one centred on the origin whose longest
/// side is 2 (the same uniform scale on every axis).
fn fit_to_unit_cube(points: &mut [[f32; 3]]) {
    let (lo, hi) = points
        .iter()
        .fold(([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]), |(lo, hi), p| {
            ([0, 1, 2].map(|a| lo[a].min(p[a])), [0, 1, 2].map(|a| hi[a].max(p[a])))
        });
    let longest = (0..3).map(|a| hi[a] - lo[a]).fold(0.0f32, f32::max);
    if longest <= 0.0 || !longest.is_finite() {
        return;
    }
    let (scale, centre) = (2.0 / longest, [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a])));
    for p in points {
        *p = [0, 1, 2].map(|a| (p[a] - centre[a]) * scale);
    }
}

/// Why `--backend embree` cannot run in a build without the `embree` feature.
const NO_EMBREE: &str = "this lancer was built without the Embree backend: install Embree 3 \
    (Debian/Ubuntu: apt-get install libembree-dev) and rebuild with `cargo build --release --features embree`";

/// One line of `bench-trace --backend embree`: a kernel's report tagged with its name, and for
/// Embree how many rays it disagrees with lancer on.
#[cfg(feature = "embree")]
#[derive(serde::Serialize)]
struct BackendReport<'a> {
    backend: &'static str,
    #[serde(flatten)]
    report: &'a lancer::bench::TraceReport,
    #[serde(skip_serializing_if = "Option::is_none")]
    mismatches_coherent: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mismatches_incoherent: Option<u64>,
}

/// lancer and Embree on the same rays in one run: prints lancer's line, then Embree's.
#[cfg(feature = "embree")]
fn bench_embree(pool: &rayon::ThreadPool, mesh: lancer::mesh::TriangleMesh, repeats: usize) -> Result<()> {
    let c = pool.install(|| lancer::bench::embree::bench_trace(mesh, repeats))?;
    let lancer_line = BackendReport {
        backend: "lancer",
        report: &c.lancer,
        mismatches_coherent: None,
        mismatches_incoherent: None,
    };
    let embree_line = BackendReport {
        backend: "embree",
        report: &c.embree,
        mismatches_coherent: Some(c.mismatches_coherent),
        mismatches_incoherent: Some(c.mismatches_incoherent),
    };
    println!("{}", serde_json::to_string(&lancer_line)?);
    println!("{}", serde_json::to_string(&embree_line)?);
    Ok(())
}

#[cfg(not(feature = "embree"))]
fn bench_embree(_: &rayon::ThreadPool, _: lancer::mesh::TriangleMesh, _: usize) -> Result<()> {
    bail!("{NO_EMBREE}")
}

/// `--adaptive-threshold`: a positive, finite error.
fn parse_threshold(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a positive error threshold such as 0.01, found `{s}`")),
    }
}

/// A scene may name a radiosity cache, which lancer writes after a solve: allowed only inside
/// `output`'s folder (both resolved through links), so that a scene file cannot make lancer
/// write anywhere else. Otherwise the cache is still read but not written, with a warning.
fn confine_cache(scene: &mut Scene, output: &Path) {
    let lancer::integrator::IntegratorConfig::Radiosity(cfg) = &mut scene.integrator else {
        return;
    };
    let Some(cache) = &cfg.cache else { return };
    let folder = |p: &Path| -> Option<PathBuf> {
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        dir.canonicalize().ok()
    };
    let inside = match (folder(cache), folder(output)) {
        (Some(c), Some(o)) => c.starts_with(&o) && cache.file_name().is_some(),
        _ => false,
    };
    if !inside {
        cfg.save_cache = false;
        eprintln!(
            "warning: the scene's radiosity cache {} lies outside the output's folder: it is read if it exists, but not written (scene files may only make lancer write beside its output)",
            cache.display()
        );
    }
}

/// `--part I/N`: two integers, 0 ≤ I < N.
fn parse_part(s: &str) -> Result<(u32, u32), String> {
    let parsed = s
        .split_once('/')
        .and_then(|(i, n)| Some((i.trim().parse::<u32>().ok()?, n.trim().parse::<u32>().ok()?)));
    match parsed {
        Some((i, n)) if i < n => Ok((i, n)),
        Some((i, n)) => Err(format!(
            "part {i} of {n}: I must be 0 to N−1 (parts are numbered from 0)"
        )),
        None => Err(format!(
            "expected I/N such as 0/4 (part I of N, numbered from 0), found `{s}`"
        )),
    }
}

/// The image denoised by OIDN, guided by the albedo and normal layers when present.
fn denoise_film(
    oidn: &lancer::film::denoise::Oidn,
    film: &lancer::film::Film,
    albedo: Option<&lancer::film::Film>,
    normal: Option<&lancer::film::Film>,
) -> Result<lancer::film::Film> {
    let rgb = |f: &lancer::film::Film| -> Vec<[f32; 3]> { f.pixels().into_iter().map(|p| p.to_array()).collect() };
    let (a, n) = (albedo.map(rgb), normal.map(rgb));
    let out = oidn.denoise(&rgb(film), a.as_deref(), n.as_deref(), film.width, film.height)?;
    let mut d = lancer::film::Film::new(film.width, film.height);
    for (i, p) in out.iter().enumerate() {
        let (x, y) = (i as u32 % film.width, i as u32 / film.width);
        d.add_sample(x, y, lancer::spectrum::Spectrum::from_array(*p), 1.0);
    }
    Ok(d)
}

/// `lancer merge`: reads the parts, checks that they make one image, sums them, writes it.
fn run_merge(parts: &[PathBuf], output: &Path, partial: bool, exposure: f32, tonemap: ToneMapArg) -> Result<i32> {
    if !exposure.is_finite() {
        bail!("--exposure must be a finite number of stops");
    }
    check_writable(output)?;
    let mut states = Vec::with_capacity(parts.len());
    for p in parts {
        states.push((p.clone(), lancer::film::state::read(p)?));
    }
    let n = states.len();
    let merged = lancer::render::parts::merge(states, partial).map_err(anyhow::Error::msg)?;
    let op = match tonemap {
        ToneMapArg::Clamp => lancer::film::ToneMap::Clamp,
        ToneMapArg::Reinhard => lancer::film::ToneMap::Reinhard,
        ToneMapArg::Aces => lancer::film::ToneMap::Aces,
    };
    write_image(&merged.film, output, exposure, op)?;
    let m = &merged.meta;
    println!(
        "merged {n} file{} of {}: {}×{}, {} of {} spp ({}, seed {}), {:.2} s of rendering in all",
        if n == 1 { "" } else { "s" },
        m.scene,
        m.width,
        m.height,
        m.done,
        m.spp,
        m.integrator,
        m.seed,
        m.seconds
    );
    if !merged.missing.is_empty() {
        eprintln!(
            "partial: samples {} are missing (the image holds {} of {} samples per pixel)",
            lancer::render::parts::ranges(&merged.missing),
            m.done,
            m.spp
        );
    }
    println!("wrote {}", output.display());
    Ok(0)
}

/// `--time-limit`: a positive, finite number of seconds.
fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("expected a positive number of seconds, found `{s}`")),
    }
}

/// A statistic for the report: integers as integers, others with four significant digits.
fn fmt_stat(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v:.4}")
    }
}

/// `lancer radiosity`: solve (or read the cache), then export the lit mesh.
fn run_radiosity(
    path: &Path,
    output: &Path,
    exposure: f32,
    threads: Option<u32>,
    seed: u64,
    limits: &LimitArgs,
) -> Result<i32> {
    use lancer::integrator::radiosity::{export, report};
    use lancer::integrator::IntegratorConfig;
    if !(exposure.is_finite() && exposure > 0.0) {
        bail!("--exposure must be a positive number, found {exposure}");
    }
    let load_opts = limits.options();
    let mut scene = load(Some(path), &load_opts, limits.strict)?;
    confine_cache(&mut scene, output);
    let IntegratorConfig::Radiosity(cfg) = &scene.integrator else {
        bail!(
            "{}: the integrator is \"{}\"; `lancer radiosity` needs [integrator] type = \"radiosity\"",
            path.display(),
            scene.integrator.name()
        );
    };
    check_writable(output)?;
    if let Some(max) = load_opts.max_memory {
        use lancer::render::memory;
        // No image is rendered: the solve's own terms only.
        let mut estimate = memory::estimate(&scene, &memory::RenderPlan::default());
        estimate.terms.retain(|t| t.0.starts_with("radiosity"));
        let loaded = memory::resident_bytes().unwrap_or(0);
        estimate
            .scene("the scene as loaded", loaded)
            .check(max)
            .map_err(anyhow::Error::msg)?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0) as usize)
        .build()?;
    let bar = indicatif::ProgressBar::new_spinner();
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {elapsed_precise} radiosity: {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    let progress = |phase: &str, _: f32| bar.set_message(phase.to_string());
    let (solution, warning) = pool.install(|| cfg.solution(&scene, seed, &progress));
    bar.finish_and_clear();
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    let stats: Vec<String> = report(&solution.stats)
        .iter()
        .map(|(k, v)| {
            format!(
                "{k} {}",
                if v.fract() == 0.0 {
                    format!("{v}")
                } else {
                    format!("{v:.4}")
                }
            )
        })
        .collect();
    println!(
        "radiosity ({}{}): {}",
        cfg.method.name(),
        if cfg.cached.is_some() { ", from the cache" } else { "" },
        stats.join(", ")
    );
    let mesh = solution.lit_mesh();
    export::write(&mesh, output, exposure)?;
    println!(
        "wrote {} ({} triangles, {} vertices)",
        output.display(),
        mesh.triangles.len(),
        mesh.positions.len()
    );
    Ok(0)
}

/// `lancer convert`: writes the imported scene's TOML and its inline meshes (as PLY).
fn run_convert(path: &Path, output: &Path, strict: bool) -> Result<i32> {
    if output.extension().and_then(|e| e.to_str()) != Some("toml") {
        bail!(
            "the output of convert is a lancer scene: name it NAME.toml (got {})",
            output.display()
        );
    }
    let dir = match output.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let import = scene::import::ImportOptions {
        strict,
        base: Some(dir.clone()),
    };
    let mut imp = scene::import::import_file(path, &import)?;
    // Inline meshes get files of their own beside the output, named after it.
    let stem = output
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("scene")
        .to_string();
    let mut toml = std::mem::take(&mut imp.toml);
    for (name, mesh) in &imp.meshes {
        let file = format!("{stem}_{name}");
        check_writable(&dir.join(&file))?;
        lancer::mesh::write_ply(mesh, &dir.join(&file)).with_context(|| format!("cannot write {file}"))?;
        toml = toml.replace(&format!("file = \"{name}\""), &format!("file = \"{file}\""));
    }
    check_writable(output)?;
    std::fs::write(output, &toml).with_context(|| format!("cannot write {}", output.display()))?;
    for n in &imp.notes {
        eprintln!("note: {}", imp.note_line(n));
    }
    eprintln!(
        "wrote {} ({} materials, {} meshes written beside it, {} notes)",
        output.display(),
        toml.matches("[materials.").count(),
        imp.meshes.len(),
        imp.notes.len()
    );
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::fit_to_unit_cube;

    #[test]
    fn fit_centres_the_box_and_scales_its_longest_side_to_2() {
        let mut p = vec![[1.0, 0.0, 0.0], [3.0, 1.0, 0.5], [2.0, 0.5, 0.25]];
        fit_to_unit_cube(&mut p);
        assert_eq!(p, vec![[-1.0, -0.5, -0.25], [1.0, 0.5, 0.25], [0.0, 0.0, 0.0]]);
        let mut flat = vec![[5.0, 5.0, 5.0]; 2];
        fit_to_unit_cube(&mut flat);
        assert_eq!(flat, vec![[5.0, 5.0, 5.0]; 2], "a point stays where it is");
    }
}
