//! The documentation and the scene parser stay in step.
//!
//! 1. **Key coverage, both ways** (`the_scene_format_page_lists_every_key_the_parser_accepts`).
//!    The parser rejects an unknown key with ``unknown field `zzz_probe`, expected one of `a`,
//!    `b`, …`` and an unknown `type` with ``unknown variant `zzz_probe`, expected …``, so the
//!    test asks the parser itself what each table accepts: it loads a minimal scene with
//!    `zzz_probe = 1` in the table (or `type = "zzz_probe"`) and reads the list out of the
//!    error. Nested tables are reached by the hand-written minimal paths in [`CONTEXTS`]; keys
//!    the parser handles outside serde (`type`, the keys every shape takes, an sdf node's
//!    `children` and `to_world`, an implicit shape's `sdf`) are listed there too, and each is
//!    checked to be accepted. Every parser key must be documented in its context's table on
//!    docs/scene-format.md, every documented key must be accepted, and every context (every
//!    `type` variant) must have a section.
//! 2. **Every TOML example parses** (`every_toml_example_in_the_docs_loads`), in docs/*.md and
//!    README.md; see [`example_scene`] for how fragments are completed.

use lancer::scene::load_str;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The unknown key and the unknown variant the probes insert.
const PROBE: &str = "zzz_probe";

/// A camera that parses, put in front of every probe scene that has none.
const CAMERA: &str = "[camera]\ntype = \"perspective\"\norigin = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n";

/// The name of the top level's context on the page (a plain `### Top level` heading).
const TOP: &str = "Top level";

/// A table of the format as the page names it, and how to reach it.
struct Context {
    /// The name in the page's `###` headings (the code span), e.g. `[[shapes]]` or `sdf`.
    name: &'static str,
    /// A scene (a [`CAMERA`] is added when it has no `[camera]`) whose parse reaches the table:
    /// `@TYPE@` stands for the `type` variant, `@KEY@` for one `key = value` pair in the table.
    template: &'static str,
    /// Whether the table has a `type` whose variants the parser lists.
    tagged: bool,
    /// Variants that need another template to reach their table.
    variant_templates: &'static [(&'static str, &'static str)],
    /// Keys the parser takes out of the table before serde sees it, so that its error message
    /// does not list them: (variant, key), variant `*` for every variant.
    extra: &'static [(&'static str, &'static str)],
    /// Keys that serde accepts for every variant but the loader narrows down per variant (an
    /// sdf node's ``a sphere node has no `size` (it takes: radius)``), each with a valid value.
    narrow: &'static [(&'static str, &'static str)],
}

const fn ctx(name: &'static str, template: &'static str) -> Context {
    Context {
        name,
        template,
        tagged: false,
        variant_templates: &[],
        extra: &[],
        narrow: &[],
    }
}

const fn tagged(name: &'static str, template: &'static str, extra: &'static [(&'static str, &'static str)]) -> Context {
    Context {
        name,
        template,
        tagged: true,
        variant_templates: &[],
        extra,
        narrow: &[],
    }
}

const IMPLICIT_SDF: &str = "[[shapes]]\ntype = \"implicit\"\nfield = \"sdf\"\nbounds = { min = [-1.0, -1.0, -1.0], max = [1.0, 1.0, 1.0] }\nsdf = { type = \"@TYPE@\", @KEY@ }\n";
const IMPLICIT_CSG: &str = "[[shapes]]\ntype = \"implicit\"\nfield = \"sdf\"\nbounds = { min = [-1.0, -1.0, -1.0], max = [1.0, 1.0, 1.0] }\nsdf = { type = \"@TYPE@\", children = [{ type = \"sphere\", radius = 0.5 }], @KEY@ }\n";

/// Every table of the format, top-level and nested. The nested ones are reached by hand: add a
/// line here when the format grows a new kind of nested table.
const CONTEXTS: &[Context] = &[
    ctx(
        TOP,
        "@KEY@\n[camera]\ntype = \"perspective\"\norigin = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n",
    ),
    tagged("[camera]", "[camera]\ntype = \"@TYPE@\"\n@KEY@\n", &[("*", "type")]),
    ctx("[film]", "[film]\n@KEY@\n"),
    tagged(
        "[integrator]",
        "[integrator]\ntype = \"@TYPE@\"\n@KEY@\n",
        &[("*", "type")],
    ),
    tagged("[sampler]", "[sampler]\ntype = \"@TYPE@\"\n@KEY@\n", &[("*", "type")]),
    tagged(
        "[materials.NAME]",
        "[materials.m]\ntype = \"@TYPE@\"\n@KEY@\n",
        &[("*", "type")],
    ),
    // The keys every shape takes are split off by parse.rs (`COMMON_SHAPE_KEYS`), and so is
    // an implicit shape's `sdf` (parsed by `parse_sdf`).
    tagged(
        "[[shapes]]",
        "[[shapes]]\ntype = \"@TYPE@\"\n@KEY@\n",
        &[
            ("*", "type"),
            ("*", "material"),
            ("*", "emission"),
            ("*", "two_sided"),
            ("*", "to_world"),
            ("*", "opacity"),
            ("implicit", "sdf"),
        ],
    ),
    tagged("[[lights]]", "[[lights]]\ntype = \"@TYPE@\"\n@KEY@\n", &[("*", "type")]),
    // Nested tables.
    // A `to_world` step is an externally tagged enum: its keys are serde's variants.
    ctx("to_world", "[[shapes]]\ntype = \"cube\"\nto_world = { @KEY@ }\n"),
    ctx(
        "rotate",
        "[[shapes]]\ntype = \"cube\"\nto_world = { rotate = { @KEY@ } }\n",
    ),
    ctx(
        "look_at",
        "[[shapes]]\ntype = \"cube\"\nto_world = { look_at = { @KEY@ } }\n",
    ),
    tagged(
        "texture",
        "[materials.m]\ntype = \"diffuse\"\nreflectance = { type = \"@TYPE@\", @KEY@ }\n",
        &[("*", "type")],
    ),
    ctx("ior", "[materials.m]\ntype = \"dielectric\"\nior = { @KEY@ }\n"),
    ctx(
        "sellmeier",
        "[materials.m]\ntype = \"dielectric\"\nior = { sellmeier = { @KEY@ } }\n",
    ),
    ctx(
        "thin_film",
        "[materials.m]\ntype = \"conductor\"\nthin_film = { @KEY@ }\n",
    ),
    // `thickness` of `thin_film` and of `thin_dielectric`: a number or this table.
    ctx(
        "thickness",
        "[materials.m]\ntype = \"thin_dielectric\"\nthickness = { @KEY@ }\n",
    ),
    // `emission`, `intensity`, `irradiance`, `radiance`: a colour or this table.
    ctx("spectrum", "[[shapes]]\ntype = \"sphere\"\nemission = { @KEY@ }\n"),
    ctx("bounds", "[[shapes]]\ntype = \"implicit\"\nbounds = { @KEY@ }\n"),
    ctx("clip", "[[shapes]]\ntype = \"implicit\"\nclip = { @KEY@ }\n"),
    ctx(
        "balls",
        "[[shapes]]\ntype = \"implicit\"\nfield = \"metaballs\"\nballs = [{ @KEY@ }]\n",
    ),
    // sdf nodes: parse_sdf takes `type`, `children` and `to_world` out; serde accepts every
    // numeric key for every node and load_implicit.rs narrows them per type.
    Context {
        name: "sdf",
        template: IMPLICIT_SDF,
        tagged: true,
        variant_templates: &[
            ("union", IMPLICIT_CSG),
            ("intersection", IMPLICIT_CSG),
            ("difference", IMPLICIT_CSG),
            ("smooth_union", IMPLICIT_CSG),
        ],
        extra: &[
            ("*", "type"),
            ("*", "to_world"),
            ("union", "children"),
            ("intersection", "children"),
            ("difference", "children"),
            ("smooth_union", "children"),
        ],
        narrow: &[
            ("radius", "0.1"),
            ("size", "[1.0, 1.0, 1.0]"),
            ("major_radius", "0.5"),
            ("minor_radius", "0.1"),
            ("height", "1.0"),
        ],
    },
];

/// (context name, variant): `None` for an untagged table, or for the section of a tagged table
/// that holds the keys every variant takes.
type Key = (String, Option<String>);

fn fill(template: &str, variant: &str, pair: &str) -> String {
    let t = template.replace("@TYPE@", variant).replace("@KEY@", pair);
    if t.contains("[camera]") {
        t
    } else {
        format!("{CAMERA}{t}")
    }
}

/// The message of the error loading `src` gives (no file, line or excerpt).
fn load_error(src: &str) -> Option<String> {
    load_str(src, &Path::new(ROOT).join("scenes/docs-probe.toml"))
        .err()
        .map(|e| e.message())
}

/// The names an error about the probe offers after "expected"; `kinds` are the accepted
/// prefixes (`unknown field`, `unknown variant`, `unknown section`).
fn offered(src: &str, kinds: &[&str]) -> Result<Vec<String>, String> {
    let msg = load_error(src).ok_or_else(|| format!("the probe scene loaded:\n{src}"))?;
    let first = msg.lines().next().unwrap_or("");
    if !kinds.iter().any(|k| first.starts_with(&format!("{k} `{PROBE}`"))) {
        return Err(format!(
            "the probe did not reach its table (expected {kinds:?} `{PROBE}`): {first}\n{src}"
        ));
    }
    if first.contains("there are no fields") || first.contains("there are no variants") {
        return Ok(Vec::new());
    }
    let i = first.find("expected ").ok_or_else(|| format!("no list in: {first}"))?;
    Ok(first[i..].split('`').skip(1).step_by(2).map(String::from).collect())
}

/// What the parser accepts: the keys of every (context, variant).
fn parser_keys() -> Result<BTreeMap<Key, BTreeSet<String>>, Vec<String>> {
    let mut out = BTreeMap::new();
    let mut errors = Vec::new();
    let probe_pair = format!("{PROBE} = 1");
    for c in CONTEXTS {
        let variants: Vec<Option<String>> = if c.tagged {
            match offered(&fill(c.template, PROBE, &probe_pair), &["unknown variant"]) {
                Ok(v) => v.into_iter().map(Some).collect(),
                Err(e) => {
                    errors.push(format!("`{}`: listing its types: {e}", c.name));
                    continue;
                }
            }
        } else {
            vec![None]
        };
        for v in variants {
            let vname = v.as_deref().unwrap_or("");
            let template = c
                .variant_templates
                .iter()
                .find(|(name, _)| *name == vname)
                .map_or(c.template, |(_, t)| *t);
            let kinds = ["unknown field", "unknown variant", "unknown section"];
            let mut keys: BTreeSet<String> = match offered(&fill(template, vname, &probe_pair), &kinds) {
                Ok(k) => k.into_iter().collect(),
                Err(e) => {
                    errors.push(format!("{}: listing its keys: {e}", show(&(c.name.into(), v.clone()))));
                    continue;
                }
            };
            // Keys the loader narrows: the first one refused gives the list it takes.
            for (key, value) in c.narrow {
                if !keys.contains(*key) {
                    continue;
                }
                let msg = load_error(&fill(template, vname, &format!("{key} = {value}"))).unwrap_or_default();
                let marker = format!("has no `{key}` (it takes: ");
                if let Some(i) = msg.find(&marker) {
                    let rest = &msg[i + marker.len()..];
                    let takes = &rest[..rest.find(')').unwrap_or(rest.len())];
                    keys.retain(|k| !c.narrow.iter().any(|(n, _)| n == k));
                    keys.extend(takes.split(", ").filter(|s| !s.is_empty()).map(String::from));
                    break;
                }
            }
            for (ev, key) in c.extra {
                if *ev != "*" && *ev != vname {
                    continue;
                }
                // An extra key (besides `type`, which reached the table already) must not be
                // unknown when it is given, even with a wrong value.
                if *key != "type" && !template.contains(&format!("{key} =")) {
                    let msg = load_error(&fill(template, vname, &format!("{key} = \"{PROBE}\""))).unwrap_or_default();
                    if msg.contains(&format!("unknown field `{key}`")) {
                        errors.push(format!(
                            "{}: the test lists `{key}` as taken out of the table by the parser, but the parser rejects it: {msg}",
                            show(&(c.name.into(), v.clone()))
                        ));
                    }
                }
                keys.insert(key.to_string());
            }
            out.insert((c.name.to_string(), v), keys);
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

fn show(k: &Key) -> String {
    match &k.1 {
        Some(v) => format!("`{}` type = \"{v}\"", k.0),
        None if k.0 == TOP => TOP.to_string(),
        None => format!("`{}`", k.0),
    }
}

/// One `###` section of the page: the contexts its heading names and the keys of its table.
struct Section {
    line: usize,
    heading: String,
    contexts: Vec<Key>,
    keys: Vec<String>,
}

/// Parses a heading: `Top level`, or code spans separated by ", " (the context names),
/// optionally followed by `type = "a" | "b"` (the variants) and a remark in parentheses.
fn parse_heading(h: &str) -> Result<Vec<Key>, String> {
    if !h.starts_with('`') {
        return if h == TOP {
            Ok(vec![(TOP.to_string(), None)])
        } else {
            Err("expected `NAME` or Top level".into())
        };
    }
    let mut names = Vec::new();
    let mut rest = h;
    while let Some(r) = rest.strip_prefix('`') {
        let end = r.find('`').ok_or("unclosed code span")?;
        names.push(r[..end].to_string());
        rest = r[end + 1..].trim_start();
        match rest.strip_prefix(',') {
            Some(r) => rest = r.trim_start(),
            None => break,
        }
    }
    let mut variants = Vec::new();
    if let Some(r) = rest.strip_prefix("type =") {
        rest = r.trim_start();
        while let Some(r) = rest.strip_prefix('"') {
            let end = r.find('"').ok_or("unclosed string")?;
            variants.push(r[..end].to_string());
            rest = r[end + 1..].trim_start();
            match rest.strip_prefix('|') {
                Some(r) => rest = r.trim_start(),
                None => break,
            }
        }
        if variants.is_empty() {
            return Err("`type =` names no variant".into());
        }
    }
    if !(rest.is_empty() || (rest.starts_with('(') && rest.ends_with(')'))) {
        return Err(format!("unexpected `{rest}` (only a remark in parentheses may follow)"));
    }
    let mut out = Vec::new();
    for n in &names {
        if variants.is_empty() {
            out.push((n.clone(), None));
        }
        for v in &variants {
            out.push((n.clone(), Some(v.clone())));
        }
    }
    Ok(out)
}

/// Splits a table row into cells at the `|` not escaped by a backslash.
fn cells(row: &str) -> Vec<String> {
    let inner = row.trim().trim_start_matches('|');
    let inner = inner.strip_suffix('|').unwrap_or(inner);
    let mut out = vec![String::new()];
    let mut prev = ' ';
    for ch in inner.chars() {
        if ch == '|' && prev != '\\' {
            out.push(String::new());
        } else {
            out.last_mut().expect("one cell").push(ch);
        }
        prev = ch;
    }
    out.into_iter().map(|c| c.trim().to_string()).collect()
}

/// The `###` sections of the page, each with the keys of the first table under it.
fn page_sections(md: &str) -> Result<Vec<Section>, Vec<String>> {
    let mut sections: Vec<Section> = Vec::new();
    let mut errors = Vec::new();
    let mut in_code = false;
    let mut table_row = 0usize; // rows seen of the current section's table (0: none yet)
    let mut table_done = false;
    for (i, line) in md.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
            continue;
        }
        if in_code {
            continue;
        }
        if let Some(h) = line.strip_prefix("### ") {
            let h = h.trim();
            match parse_heading(h) {
                Ok(contexts) => sections.push(Section {
                    line: i + 1,
                    heading: h.to_string(),
                    contexts,
                    keys: Vec::new(),
                }),
                Err(e) => errors.push(format!("docs/scene-format.md:{}: heading `### {h}`: {e}", i + 1)),
            }
            table_row = 0;
            table_done = false;
            continue;
        }
        if line.starts_with("## ") || line.starts_with("# ") {
            table_done = true;
            continue;
        }
        let Some(section) = sections.last_mut() else { continue };
        if table_done {
            continue;
        }
        if line.trim_start().starts_with('|') {
            table_row += 1;
            // Row 1 is the header, row 2 the separator.
            if table_row == 1 && cells(line) != ["key", "type", "default", "meaning"] {
                errors.push(format!(
                    "docs/scene-format.md:{}: in `### {}`, the table's header is not `| key | type | default | meaning |`",
                    i + 1,
                    section.heading
                ));
            }
            if table_row > 2 {
                let first = cells(line).into_iter().next().unwrap_or_default();
                let key = first.strip_prefix('`').and_then(|k| k.strip_suffix('`'));
                match key {
                    Some(k) if !k.contains('`') && !k.is_empty() => section.keys.push(k.to_string()),
                    _ => errors.push(format!(
                        "docs/scene-format.md:{}: in `### {}`, the first cell `{first}` is not one key as a code span",
                        i + 1,
                        section.heading
                    )),
                }
            }
        } else if table_row > 0 {
            table_done = true;
        }
    }
    for s in &sections {
        if s.keys.is_empty() && !s.contexts.is_empty() {
            errors.push(format!(
                "docs/scene-format.md:{}: `### {}` has no table of keys",
                s.line, s.heading
            ));
        }
    }
    if errors.is_empty() {
        Ok(sections)
    } else {
        Err(errors)
    }
}

#[test]
fn the_scene_format_page_lists_every_key_the_parser_accepts() {
    let parser = parser_keys().unwrap_or_else(|e| panic!("probing the parser failed:\n{}", e.join("\n")));
    let md = std::fs::read_to_string(Path::new(ROOT).join("docs/scene-format.md")).expect("docs/scene-format.md");
    let sections = page_sections(&md).unwrap_or_else(|e| panic!("{}", e.join("\n")));
    let mut errors = Vec::new();

    // Documented keys per (context, variant) and per shared section (context, None).
    let mut documented: BTreeMap<Key, BTreeMap<String, usize>> = BTreeMap::new();
    let tagged_names: BTreeSet<&str> = CONTEXTS.iter().filter(|c| c.tagged).map(|c| c.name).collect();
    for s in &sections {
        for c in &s.contexts {
            let known = parser.contains_key(c) || (c.1.is_none() && tagged_names.contains(c.0.as_str()));
            if !known {
                errors.push(format!(
                    "docs/scene-format.md:{}: `### {}` names {}, which the parser does not have",
                    s.line,
                    s.heading,
                    show(c)
                ));
                continue;
            }
            let entry = documented.entry(c.clone()).or_default();
            for k in &s.keys {
                if entry.insert(k.clone(), s.line).is_some() {
                    errors.push(format!(
                        "docs/scene-format.md:{}: {}: `{k}` is documented twice",
                        s.line,
                        show(c)
                    ));
                }
            }
        }
    }
    let mut total = 0;
    for (ctx, keys) in &parser {
        total += keys.len();
        let Some(own) = documented.get(ctx) else {
            errors.push(format!("{}: no section on docs/scene-format.md", show(ctx)));
            continue;
        };
        let shared = documented.get(&(ctx.0.clone(), None)).filter(|_| ctx.1.is_some());
        let doc: BTreeSet<&String> = own.keys().chain(shared.into_iter().flat_map(|s| s.keys())).collect();
        for k in keys {
            if !doc.contains(k) {
                errors.push(format!(
                    "{}: the parser accepts `{k}`, but docs/scene-format.md does not document it",
                    show(ctx)
                ));
            }
        }
        for k in doc {
            if !keys.contains(k) {
                errors.push(format!(
                    "{}: docs/scene-format.md documents `{k}`, but the parser rejects it",
                    show(ctx)
                ));
            }
        }
    }
    eprintln!("{} contexts, {total} keys checked", parser.len());
    assert!(
        errors.is_empty(),
        "docs/scene-format.md and the parser disagree:\n{}",
        errors.join("\n")
    );
}

/// A fenced ```toml block of a Markdown file.
struct Block {
    file: String,
    line: usize,
    text: String,
}

/// The ```toml blocks of `md`, without the fence's indentation (```toml,ignore blocks and
/// other languages are skipped).
fn toml_blocks(file: &str, md: &str) -> Vec<Block> {
    enum State {
        Text,
        Skip,
        Toml(Block, usize),
    }
    let mut out = Vec::new();
    let mut state = State::Text;
    for (i, line) in md.lines().enumerate() {
        let trimmed = line.trim_start();
        let fence = trimmed.starts_with("```");
        state = match state {
            State::Text if fence => {
                let indent = line.len() - trimmed.len();
                if trimmed[3..].trim() == "toml" {
                    let b = Block {
                        file: file.to_string(),
                        line: i + 1,
                        text: String::new(),
                    };
                    State::Toml(b, indent)
                } else {
                    State::Skip
                }
            }
            State::Text => State::Text,
            State::Skip if fence => State::Text,
            State::Skip => State::Skip,
            State::Toml(b, _) if fence => {
                out.push(b);
                State::Text
            }
            State::Toml(mut b, indent) => {
                let cut = (line.len() - line.trim_start_matches(' ').len()).min(indent);
                b.text.push_str(&line[cut..]);
                b.text.push('\n');
                State::Toml(b, indent)
            }
        };
    }
    out
}

/// The scene a docs block stands for, and where it is loaded from.
///
/// A block with a `[camera]` table is a complete scene. Any other block is a fragment, completed
/// by the built-in default scene `scenes/cornell.toml`: each of the fragment's top-level tables
/// replaces the Cornell box's table of that name (`[film]`, `[integrator]`, `[sampler]`),
/// except that `[materials.NAME]` tables are added to the box's materials (replacing one of
/// the same name) and `[[shapes]]` and `[[lights]]` are added to the box's. A fragment's
/// shapes may therefore use the box's materials (`white`, `red`, `green`, `mirror`, `glass`,
/// `shiny`). Both kinds are loaded as if they were a file in scenes/ (assets as
/// `assets/…`); if that fails, as a file at the repository's root (`scenes/assets/…`).
fn example_scene(block: &str) -> Result<(String, bool), String> {
    let fragment: toml::Table = block.parse().map_err(|e| format!("not valid TOML: {e}"))?;
    if fragment.contains_key("camera") {
        return Ok((block.to_string(), true));
    }
    let base = std::fs::read_to_string(Path::new(ROOT).join("scenes/cornell.toml")).expect("scenes/cornell.toml");
    let mut scene: toml::Table = base.parse().expect("cornell.toml is TOML");
    for (key, value) in fragment {
        match (key.as_str(), value, scene.get_mut(&key)) {
            ("materials", toml::Value::Table(m), Some(toml::Value::Table(base))) => base.extend(m),
            ("shapes" | "lights", toml::Value::Array(a), Some(toml::Value::Array(base))) => base.extend(a),
            (_, value, _) => {
                scene.insert(key, value);
            }
        }
    }
    let src = toml::to_string(&scene).map_err(|e| format!("cannot write the completed scene: {e}"))?;
    Ok((src, false))
}

fn load_example(src: &str) -> Result<(), String> {
    let mut errs = Vec::new();
    for dir in ["scenes", "."] {
        let path: PathBuf = Path::new(ROOT).join(dir).join("docs-example.toml");
        match load_str(src, &path) {
            Ok(_) => return Ok(()),
            Err(e) => errs.push(format!("as {dir}/docs-example.toml: {e}")),
        }
    }
    Err(errs.join("\n"))
}

#[test]
fn every_toml_example_in_the_docs_loads() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("docs"))
        .expect("docs/")
        .map(|e| e.expect("docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    files.sort();
    files.push(Path::new(ROOT).join("README.md"));
    let mut failures = Vec::new();
    let (mut complete, mut fragments) = (0, 0);
    for path in &files {
        let name = path.strip_prefix(ROOT).unwrap_or(path).display().to_string();
        let md = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{name}: {e}"));
        for b in toml_blocks(&name, &md) {
            let first = b.text.lines().next().unwrap_or("").trim().to_string();
            let result = example_scene(&b.text).and_then(|(src, whole)| {
                if whole {
                    complete += 1;
                } else {
                    fragments += 1;
                }
                load_example(&src)
            });
            if let Err(e) = result {
                failures.push(format!("{}:{}: the block starting `{first}`: {e}", b.file, b.line));
            }
        }
    }
    eprintln!(
        "{} files: {complete} complete scenes and {fragments} fragments loaded or tried",
        files.len()
    );
    assert!(
        failures.is_empty(),
        "TOML examples that do not load:\n\n{}",
        failures.join("\n\n")
    );
}

/// The example checker itself: blocks are found (indented ones too, ```toml,ignore and other
/// languages skipped), a fragment may use the Cornell box's materials, and a block that does not
/// load (an undefined material, a duplicate key, a misspelt key) fails.
#[test]
fn the_example_checker_tells_good_blocks_from_bad() {
    let md = "```toml\n[film]\n```\n```toml,ignore\nbad\n```\n  ```toml\n  [film]\n  spp = 4\n  ```\n```rust\nfn x() {}\n```\n";
    let blocks = toml_blocks("x.md", md);
    assert_eq!(blocks.len(), 2);
    assert_eq!((blocks[1].line, blocks[1].text.as_str()), (7, "[film]\nspp = 4\n"));
    let check = |b: &str| example_scene(b).and_then(|(src, _)| load_example(&src));
    check("[[shapes]]\ntype = \"sphere\"\nmaterial = \"mirror\"\n").expect("uses a Cornell box material");
    for bad in [
        "[[shapes]]\ntype = \"sphere\"\nmaterial = \"gold\"\n",
        "[integrator]\ntype = \"photon\"\ntype = \"sppm\"\n",
        "[film]\nwidht = 320\n",
        "radius = 1.0\n",
    ] {
        assert!(check(bad).is_err(), "{bad}");
    }
}

/// Prints what the parser accepts (run with `--ignored --nocapture` when writing the page).
#[test]
#[ignore]
fn print_parser_keys() {
    for (k, keys) in parser_keys().unwrap_or_else(|e| panic!("{}", e.join("\n"))) {
        println!("{}: {}", show(&k), keys.into_iter().collect::<Vec<_>>().join(", "));
    }
}
