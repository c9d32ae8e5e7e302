//! `reach config --annotate`: the printed configuration with a comment
//! above each table and key giving its meaning and unit. [`KEY_DOCS`] is
//! the one table of what each key means; a test checks that it names every
//! key of the configuration (the default-hidden ones included) and nothing
//! else, so that no key is added without its annotation.

/// Every table and key of a configuration and what it means, with its unit,
/// by its dotted path; the tables of an array of tables are `name[]`
/// (`arm.segments[].length` is every segment's length).
pub const KEY_DOCS: &[(&str, &str)] = &[
    (
        "arm",
        "The arm: its segments, the mass and inertia factors and the initial posture",
    ),
    (
        "arm.mass_scale",
        "Factor applied to every segment's mass (dimensionless; the paper uses 0.3)",
    ),
    (
        "arm.inertia_scale",
        "Factor applied to every segment's inertia (dimensionless; 1 in our reading)",
    ),
    (
        "arm.initial_angles_deg",
        "Initial joint angles, one per segment, shoulder first (degrees)",
    ),
    (
        "arm.segments[]",
        "One rigid segment of the arm, from the shoulder outwards, before scaling",
    ),
    (
        "arm.segments[].name",
        "The segment's name, for messages and output",
    ),
    (
        "arm.segments[].length",
        "Length from the proximal to the distal joint (m)",
    ),
    ("arm.segments[].mass", "Mass before arm.mass_scale (kg)"),
    (
        "arm.segments[].inertia",
        "Moment of inertia about z through the centre of mass, before arm.inertia_scale (kg m^2)",
    ),
    (
        "arm.segments[].com_fraction",
        "Centre of mass as a fraction of the length from the proximal joint, in [0, 1]",
    ),
    (
        "world",
        "The world the arm lives in: gravity and ODE's solver settings",
    ),
    (
        "world.gravity",
        "Gravity in the sagittal x-y plane, [x, y] (m/s^2)",
    ),
    (
        "world.erp",
        "ODE's error reduction parameter, in [0, 1] (dimensionless; MatODE: 0.2)",
    ),
    ("world.cfm", "ODE's constraint force mixing, >= 0 (MatODE: 0)"),
    (
        "world.stepper",
        "ODE's step function: \"step\" (dWorldStep, MatODE's) or \"quick\"",
    ),
    (
        "world.quick_iterations",
        "Iterations of the quick stepper (count)",
    ),
    (
        "target",
        "The task: r(t) = (cx, cy - amplitude sin(2 pi frequency t))",
    ),
    ("target.center", "Centre of the motion, [cx, cy] (m)"),
    ("target.amplitude", "Vertical amplitude (m)"),
    ("target.frequency", "Frequency of the motion (Hz)"),
    (
        "controller",
        "The controller and the gains of eq. (1) (the paper gives none)",
    ),
    (
        "controller.kind",
        "The controller of `reach run`: \"pd\" or \"tacit\"",
    ),
    ("controller.k", "Attractive-field stiffness k (N/m)"),
    (
        "controller.a",
        "Per-joint stiffness A toward the neutral posture (N m/rad)",
    ),
    ("controller.b", "Per-joint damping B (N m s/rad)"),
    (
        "controller.c",
        "Per-joint integral gains C (1/s); unused by PD",
    ),
    (
        "controller.neutral_deg",
        "Neutral posture for the A term (degrees); empty means the initial posture",
    ),
    (
        "controller.integral",
        "What the integral accumulates: \"feedback\" (default) or \"output\"",
    ),
    ("sim", "The time grid and the engine"),
    ("sim.duration", "Simulated time (s)"),
    (
        "sim.control_period",
        "Control period (s); whole steps in the task period 1/target.frequency",
    ),
    (
        "sim.substeps",
        "Physics sub-steps per control period, torque held over them (count)",
    ),
    ("sim.engine", "The engine: \"ode\" or \"rigid\""),
    (
        "sim.integrator",
        "The rigid engine's integrator: \"sie\" (semi-implicit Euler) or \"rk4\"; used wherever a rigid engine runs (--engine rigid, the assessment's engine agreement, reach xval); ODE steps with its own method",
    ),
    (
        "sim.sampling",
        "Where metrics and series sample the run: \"control\" (each control period) or \"physics\"",
    ),
    ("metrics", "The measurement windows and Table I's times"),
    (
        "metrics.table_times",
        "Times at which Table I reports the energy of the cycle window ending there (s)",
    ),
    (
        "metrics.energy",
        "How Table I reads a window's energy (J): \"2pi-integral\" or \"2pi-mean-power\"",
    ),
    (
        "plausibility",
        "What `reach assess` accepts as a human arm's motion (optional)",
    ),
    (
        "plausibility.range_of_motion_deg",
        "Each joint's allowed angle range [lo, hi] (degrees)",
    ),
    (
        "plausibility.max_rms_error_fraction",
        "Largest last-cycle RMS tracking error, a fraction of the target's peak-to-peak excursion",
    ),
    (
        "load",
        "A point mass taken in the hand part-way through (optional)",
    ),
    ("load.mass", "The load's mass at the fingertip (kg); 0 is no load"),
    (
        "load.at",
        "When the load is taken (s from the start), whole control periods",
    ),
    (
        "lesion",
        "A lesion of the learned integral part-way through (optional)",
    ),
    (
        "lesion.kind",
        "What the lesion does: \"none\", \"hold\" (learning stops) or \"reset\" (learned part erased)",
    ),
    (
        "lesion.at",
        "When the lesion happens (s from the start), whole control periods",
    ),
];

/// What [`KEY_DOCS`] says of the table or key at `path`.
pub fn key_doc(path: &str) -> Option<&'static str> {
    KEY_DOCS.iter().find(|(k, _)| *k == path).map(|(_, d)| *d)
}

/// `toml_text` (a configuration as [`super::Config::to_toml`] prints it)
/// with a `# ...` line from [`KEY_DOCS`] above each table header and each
/// key; every other line as it was. Lines inside multi-line values (arrays,
/// strings) are left alone, and a key the table does not know gets no
/// comment.
pub fn annotate(toml_text: &str) -> String {
    let mut out = String::with_capacity(2 * toml_text.len());
    let mut table = String::new();
    let mut scan = Scan::default();
    for line in toml_text.split_inclusive('\n') {
        if scan.open.is_none() && scan.depth == 0 {
            let path = if let Some(inner) = header(line) {
                table = inner;
                Some(table.clone())
            } else {
                bare_key(line).map(|k| {
                    if table.is_empty() {
                        k.to_string()
                    } else {
                        format!("{table}.{k}")
                    }
                })
            };
            if let Some(doc) = path.as_deref().and_then(key_doc) {
                out.push_str("# ");
                out.push_str(doc);
                out.push('\n');
            }
            if header(line).is_some() {
                out.push_str(line);
                continue;
            }
        }
        scan.line(line);
        out.push_str(line);
    }
    out
}

/// The path of a table header line: `arm` for `[arm]`, `arm.segments[]`
/// for `[[arm.segments]]`.
fn header(line: &str) -> Option<String> {
    let t = line.trim();
    if let Some(inner) = t.strip_prefix("[[").and_then(|t| t.strip_suffix("]]")) {
        Some(format!("{}[]", inner.trim()))
    } else {
        let inner = t.strip_prefix('[')?.strip_suffix(']')?;
        Some(inner.trim().to_string())
    }
}

/// The bare (possibly dotted) key a `key = value` line starts with.
fn bare_key(line: &str) -> Option<&str> {
    let end = line
        .find(|c: char| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')))
        .unwrap_or(line.len());
    let rest = line[end..].trim_start();
    (end > 0 && rest.starts_with('=')).then(|| &line[..end])
}

/// Where the text is at the end of a line: inside a multi-line string (its
/// delimiter) and how many arrays or inline tables deep.
#[derive(Default)]
struct Scan {
    open: Option<&'static str>,
    depth: usize,
}

impl Scan {
    /// Moves past `line`.
    fn line(&mut self, line: &str) {
        let b = line.as_bytes();
        let mut i = 0;
        while i < b.len() {
            if let Some(delim) = self.open {
                match close(&b[i..], delim) {
                    Some(n) => {
                        i += n;
                        self.open = None;
                    }
                    None => return,
                }
                continue;
            }
            match b[i] {
                b'#' => return,
                b'[' | b'{' => self.depth += 1,
                b']' | b'}' => self.depth = self.depth.saturating_sub(1),
                q @ (b'"' | b'\'') => {
                    let (triple, single) = if q == b'"' {
                        ("\"\"\"", "\"")
                    } else {
                        ("'''", "'")
                    };
                    if b[i..].starts_with(triple.as_bytes()) {
                        self.open = Some(triple);
                        i += 3;
                        continue;
                    }
                    match close(&b[i + 1..], single) {
                        Some(n) => i += n,
                        None => return,
                    }
                }
                _ => {}
            }
            i += 1;
        }
    }
}

/// How many bytes of `b` end with the first `delim` that closes a string
/// (a backslash escapes in basic strings; a closing `"""` may be preceded
/// by up to two quotes of the string's own).
fn close(b: &[u8], delim: &str) -> Option<usize> {
    let d = delim.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if d[0] == b'"' && b[i] == b'\\' {
            i += 2;
            continue;
        }
        if b[i..].starts_with(d) {
            let mut end = i + d.len();
            while d.len() == 3 && end < b.len() && b[end] == d[0] && end < i + 5 {
                end += 1;
            }
            return Some(end);
        }
        i += 1;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::super::{preset_tree, Config, PRESETS};
    use super::*;

    /// Every table and key path of `tree` under `prefix`, as [`KEY_DOCS`]
    /// names them.
    fn paths(tree: &toml::Value, prefix: &str, out: &mut Vec<String>) {
        let Some(table) = tree.as_table() else {
            return;
        };
        for (k, v) in table {
            let path = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(_) => {
                    out.push(path.clone());
                    paths(v, &path, out);
                }
                toml::Value::Array(a) if !a.is_empty() && a.iter().all(|x| x.is_table()) => {
                    let path = format!("{path}[]");
                    out.push(path.clone());
                    for x in a {
                        paths(x, &path, out);
                    }
                }
                _ => out.push(path),
            }
        }
    }

    /// The paper configuration with every default-hidden key printed.
    fn everything_printed() -> Config {
        Config::load(
            None,
            &[
                "sim.sampling=physics".into(),
                "metrics.energy=\"2pi-mean-power\"".into(),
                "plausibility.max_rms_error_fraction=0.5".into(),
                "load.mass=0.5".into(),
                "load.at=2".into(),
                "lesion.kind=hold".into(),
                "lesion.at=3".into(),
            ],
        )
        .unwrap()
        .into_inner()
    }

    #[test]
    fn every_key_has_its_annotation_and_every_annotation_its_key() {
        let mut all = Vec::new();
        paths(
            &toml::Value::try_from(Config::paper()).unwrap(),
            "",
            &mut all,
        );
        paths(&preset_tree("paper").unwrap(), "", &mut all);
        all.sort();
        all.dedup();
        let missing: Vec<&String> = all.iter().filter(|p| key_doc(p).is_none()).collect();
        assert!(missing.is_empty(), "KEY_DOCS lacks {missing:?}");
        let stale: Vec<&str> = KEY_DOCS
            .iter()
            .map(|(k, _)| *k)
            .filter(|k| !all.iter().any(|p| p == k))
            .collect();
        assert!(stale.is_empty(), "KEY_DOCS names no key {stale:?}");
        let mut names: Vec<&str> = KEY_DOCS.iter().map(|(k, _)| *k).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), KEY_DOCS.len(), "a key is named twice");
        assert!(KEY_DOCS.iter().all(|(_, d)| !d.contains('\n')));
    }

    #[test]
    fn the_annotated_text_parses_back_and_only_adds_comments() {
        let mut configs: Vec<Config> = PRESETS
            .iter()
            .map(|p| Config::preset(p).unwrap().into_inner())
            .collect();
        configs.push(everything_printed());
        for c in configs {
            let text = c.to_toml();
            let annotated = annotate(&text);
            let back: Config = toml::from_str(&annotated).unwrap();
            assert_eq!(back, c);
            let stripped: String = annotated
                .split_inclusive('\n')
                .filter(|l| !l.starts_with("# "))
                .collect();
            assert_eq!(stripped, text);
            // A comment above every header and every key line.
            let lines: Vec<&str> = annotated.lines().collect();
            for (i, l) in lines.iter().enumerate() {
                if header(l).is_some() || bare_key(l).is_some() {
                    assert!(i > 0 && lines[i - 1].starts_with("# "), "{l}");
                }
            }
        }
        let a = annotate(&everything_printed().to_toml());
        for needle in [
            "# Length from the proximal to the distal joint (m)\nlength = 0.31\n",
            "# Attractive-field stiffness k (N/m)\nk = 100.0\n",
            "# The load's mass at the fingertip (kg); 0 is no load\nmass = 0.5\n",
            "# One rigid segment of the arm, from the shoulder outwards, before scaling\n\
             [[arm.segments]]\n",
        ] {
            assert!(a.contains(needle), "{needle:?} not in\n{a}");
        }
    }

    #[test]
    fn lines_inside_strings_and_arrays_are_left_alone() {
        let mut c = everything_printed();
        c.arm.segments[0].name = "a\nlength = 9\n[world]\n\"\"x'''".into();
        c.arm.segments[1].name = "b # ] [ = \"".into();
        c.arm.segments[2].name = "c\\\nlength = 8 [\n".into();
        let text = c.to_toml();
        let annotated = annotate(&text);
        assert_eq!(toml::from_str::<Config>(&annotated).unwrap(), c);
        assert_eq!(annotated.matches("# The world the arm").count(), 1);
        // The key after the multi-line name is still annotated.
        assert!(
            annotated.contains("joint (m)\nlength = 0.31\n"),
            "{annotated}"
        );
        // Two more in the names, neither annotated.
        assert_eq!(annotated.matches("\nlength = ").count(), 5);
        assert_eq!(annotated.matches("joint (m)\nlength = ").count(), 3);
        assert!(annotated.contains("(degrees)\nrange_of_motion_deg = [\n"));
    }
}
