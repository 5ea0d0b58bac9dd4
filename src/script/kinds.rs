//! What each kind is beyond its state scripts, from the files in its folder of every layer:
//! `kind.toml` (a modded kind's definition, and any kind's `[settings]`) and `attacks.toml`
//! (its attacks, `game/attacks.rs`). Layers merge key by key: a mod's `kind.toml` that sets
//! only `[settings] chase_speed = 4` changes that one setting.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::game::attacks::{self, AttackSet};
use crate::game::enemy::{register_kind, Datum, KindDef, Role, MAX_NAME_BYTES, MAX_TEXT_BYTES};
use crate::game::names::try_intern;

use super::layers::{self, Layer};
use super::{relative, ScriptError, MAX_KIND_FILE_BYTES};

/// Settings one kind may have.
pub const MAX_SETTINGS: usize = 64;

/// The built-in kinds: their `kind.toml` may hold only `[settings]`.
pub const BUILT_IN: &[&str] = &["soldier", "sentinel", "boss"];
/// Spawn names that are not enemies, so no kind may take them.
const RESERVED: &[&str] = &["soldier", "sentinel", "boss", "player", "potion", "arena_gate"];
/// The figures a kind may be drawn with.
pub const FIGURES: &[&str] = &["soldier.glb", "sentinel.glb", "boss.glb", "hero.glb"];

/// A kind's data for its scripts: its attacks and its settings.
#[derive(Clone, Debug, Default)]
pub struct KindData {
    pub attacks: Arc<AttackSet>,
    pub settings: Arc<BTreeMap<String, Datum>>,
    /// The attack-token pool it takes turns in (`token_pool` in its kind.toml).
    pub token_pool: Option<&'static str>,
}

/// One file of one kind in one layer, as the report and errors name it.
struct KindFileText {
    shown: String,
    text: String,
}

/// The `name` files (kind.toml, attacks.toml) of every kind folder in `layers`, by kind,
/// lowest layer first. Unreadable files are problems.
fn read_kind_files(
    root: &Path,
    layers: &[Layer],
    name: &str,
    problems: &mut Vec<ScriptError>,
) -> BTreeMap<String, Vec<KindFileText>> {
    let mut out: BTreeMap<String, Vec<KindFileText>> = BTreeMap::new();
    for layer in layers {
        for dir in layers::kind_dirs(layer).unwrap_or_default() {
            let path = dir.join(name);
            if std::fs::symlink_metadata(&path).is_err() {
                continue;
            }
            let kind = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let shown = relative(root, &path);
            match crate::bounded_read::read_text(&path, MAX_KIND_FILE_BYTES) {
                Ok(text) => out.entry(kind).or_default().push(KindFileText { shown, text }),
                Err(message) => problems.push(ScriptError { path: shown, line: 0, message }),
            }
        }
    }
    out
}

/// Every file this module reads, for hot reload's change check.
pub fn data_files(layers: &[Layer]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for layer in layers {
        for dir in layers::kind_dirs(layer).unwrap_or_default() {
            for name in ["kind.toml", "attacks.toml"] {
                if std::fs::symlink_metadata(dir.join(name)).is_ok() {
                    out.push(dir.join(name));
                }
            }
        }
        let tokens = layer.dir.join("ai").join(TOKENS_FILE);
        if std::fs::symlink_metadata(&tokens).is_ok() {
            out.push(tokens);
        }
    }
    out
}

/// A layer's attack-token pools (`ai/tokens.toml`, `game/tokens.rs`).
pub const TOKENS_FILE: &str = "tokens.toml";

/// The token pools of `layers`, merged key by key over the shipped ones, and the problems.
pub fn token_pools(root: &Path, layers: &[Layer]) -> (BTreeMap<&'static str, u32>, Vec<ScriptError>) {
    // A root without its own tokens.toml (a test's copy, a whole replacement root) still
    // has the shipped pools its kinds may name.
    let mut pools = crate::game::tokens::shipped();
    let mut problems = Vec::new();
    for layer in layers {
        let path = layer.dir.join("ai").join(TOKENS_FILE);
        if std::fs::symlink_metadata(&path).is_err() {
            continue;
        }
        let shown = relative(root, &path);
        match crate::bounded_read::read_text(&path, MAX_KIND_FILE_BYTES) {
            Ok(text) => {
                for (line, message) in crate::game::tokens::parse(&text, &mut pools, &try_intern) {
                    problems.push(ScriptError { path: shown.clone(), line, message });
                }
            }
            Err(message) => problems.push(ScriptError { path: shown, line: 0, message }),
        }
    }
    (pools, problems)
}

/// The line in `text` where `key` is set (`key =` at a line's start), for messages.
fn line_of_key(text: &str, key: &str) -> usize {
    text.lines()
        .position(|l| {
            let l = l.trim_start();
            l.strip_prefix(key).is_some_and(|rest| rest.trim_start().starts_with('='))
        })
        .map_or(0, |i| i + 1)
}

/// `kind.toml` merged over the layers, key by key (and `[settings]` key by key), with the
/// file that set each key last (for messages).
struct MergedKindFile {
    table: toml::Table,
    settings: toml::Table,
    /// key (or `settings.key`) -> (file shown, its text's line of the key)
    origin: BTreeMap<String, (String, usize)>,
}

fn merge_kind_files(files: &[KindFileText], problems: &mut Vec<ScriptError>) -> Option<MergedKindFile> {
    let mut m = MergedKindFile { table: toml::Table::new(), settings: toml::Table::new(), origin: BTreeMap::new() };
    let mut any = false;
    for f in files {
        let t: toml::Table = match toml::from_str(&f.text) {
            Ok(t) => t,
            Err(e) => {
                let line = e.span().map_or(0, |s| f.text[..s.start].matches('\n').count() + 1);
                problems.push(ScriptError { path: f.shown.clone(), line, message: e.message().to_string() });
                continue;
            }
        };
        any = true;
        for (k, v) in t {
            if k == "settings" {
                let toml::Value::Table(s) = v else {
                    problems.push(ScriptError {
                        path: f.shown.clone(),
                        line: line_of_key(&f.text, "settings"),
                        message: "settings must be a table ([settings])".into(),
                    });
                    continue;
                };
                for (sk, sv) in s {
                    m.origin.insert(format!("settings.{sk}"), (f.shown.clone(), line_of_key(&f.text, &sk)));
                    m.settings.insert(sk, sv);
                }
            } else {
                m.origin.insert(k.clone(), (f.shown.clone(), line_of_key(&f.text, &k)));
                m.table.insert(k, v);
            }
        }
    }
    any.then_some(m)
}

/// A kind's settings, checked: numbers (finite), integers, true/false, or short text; the
/// type a lower layer gave a setting stays its type.
fn settings_of(kind: &str, files: &[KindFileText], problems: &mut Vec<ScriptError>) -> BTreeMap<String, Datum> {
    let mut out: BTreeMap<String, Datum> = BTreeMap::new();
    for f in files {
        let Ok(t) = toml::from_str::<toml::Table>(&f.text) else { continue };
        let Some(toml::Value::Table(s)) = t.get("settings") else { continue };
        for (k, v) in s {
            let line = line_of_key(&f.text, k);
            let problem = |message: String| ScriptError { path: f.shown.clone(), line, message };
            if k.is_empty() || k.len() > MAX_NAME_BYTES {
                problems.push(problem(format!("settings: a name of 1 to {MAX_NAME_BYTES} bytes")));
                continue;
            }
            let d = match v {
                toml::Value::Boolean(b) => Datum::Bool(*b),
                toml::Value::Integer(i) => Datum::Int(*i),
                toml::Value::Float(x) if x.is_finite() => Datum::Num(*x),
                toml::Value::String(s) if s.len() <= MAX_TEXT_BYTES => Datum::Text(s.clone()),
                other => {
                    problems.push(problem(format!(
                        "settings.{k}: a setting is a finite number, an integer, true/false or a text of at most \
                         {MAX_TEXT_BYTES} bytes, not this {}",
                        other.type_str()
                    )));
                    continue;
                }
            };
            if let Some(old) = out.get(k) {
                let same = std::mem::discriminant(old) == std::mem::discriminant(&d)
                    || matches!((old, &d), (Datum::Num(_), Datum::Int(_)));
                if !same {
                    problems.push(problem(format!(
                        "settings.{k}: a layer below makes {kind}'s '{k}' a {}; this makes it a {} (keep its type)",
                        type_name(old),
                        type_name(&d)
                    )));
                    continue;
                }
            }
            let d = match (out.get(k), d) {
                (Some(Datum::Num(_)), Datum::Int(i)) => Datum::Num(i as f64),
                (_, d) => d,
            };
            if !out.contains_key(k) && out.len() >= MAX_SETTINGS {
                problems.push(problem(format!("more than {MAX_SETTINGS} settings for {kind}")));
                continue;
            }
            out.insert(k.clone(), d);
        }
    }
    out
}

/// Whether problem `p` is about a file of `kind`'s folder (`.../ai/<kind>/...`).
pub fn is_about(p: &ScriptError, kind: &str) -> bool {
    p.path.contains(&format!("ai/{kind}/"))
}

pub fn type_name(d: &Datum) -> &'static str {
    match d {
        Datum::Bool(_) => "boolean",
        Datum::Int(_) => "integer",
        Datum::Num(_) => "number",
        Datum::Text(_) => "string",
    }
}

/// Every kind's data (attacks and settings) from `layers`; a built-in kind without an
/// `attacks.toml` in any layer keeps the shipped attacks.
pub fn kind_data(root: &Path, layers: &[Layer]) -> (BTreeMap<String, KindData>, Vec<ScriptError>) {
    let mut problems = Vec::new();
    let kind_files = read_kind_files(root, layers, "kind.toml", &mut problems);
    let attack_files = read_kind_files(root, layers, "attacks.toml", &mut problems);
    let mut kinds: BTreeMap<String, KindData> = BTreeMap::new();
    for k in BUILT_IN {
        kinds.insert(k.to_string(), KindData { attacks: attacks::shipped(k), ..Default::default() });
    }
    for (kind, files) in &attack_files {
        let texts: Vec<(String, String)> = files.iter().map(|f| (f.shown.clone(), f.text.clone())).collect();
        let (set, ps) = attacks::merge(&texts, &try_intern);
        problems.extend(ps.into_iter().map(|p| ScriptError { path: p.path, line: p.line, message: p.message }));
        kinds.entry(kind.clone()).or_default().attacks = Arc::new(set);
    }
    let (pools, pool_problems) = token_pools(root, layers);
    problems.extend(pool_problems);
    for (kind, files) in &kind_files {
        let settings = settings_of(kind, files, &mut problems);
        let entry = kinds.entry(kind.clone()).or_default();
        entry.settings = Arc::new(settings);
        let mut quiet = Vec::new();
        let Some(merged) = merge_kind_files(files, &mut quiet) else { continue };
        let Some(v) = merged.table.get("token_pool") else { continue };
        let (path, line) = merged.origin.get("token_pool").cloned().unwrap_or_default();
        let known = || pools.keys().copied().collect::<Vec<_>>().join(", ");
        match v.as_str() {
            Some(name) if pools.contains_key(name) => entry.token_pool = try_intern(name).ok(),
            Some(name) => problems.push(ScriptError {
                path,
                line,
                message: format!("token_pool '{name}' is no pool of ai/tokens.toml (it has: {})", known()),
            }),
            None => problems.push(ScriptError { path, line, message: "token_pool must be a pool's name".into() }),
        }
    }
    (kinds, problems)
}

/// `ai/<kind>/kind.toml` merged over the layers: what a modded kind is.
#[derive(Default)]
struct KindFile {
    hp: Option<f32>,
    radius: Option<f32>,
    height: Option<f32>,
    figure: Option<String>,
    first_state: Option<String>,
    staggers: Option<bool>,
    role: Option<String>,
    title: Option<String>,
    poise: Option<f32>,
}

/// The merged table as a `KindFile`: every key known and of its type, or the first key
/// that is not (with what it should be).
fn kind_file(table: &toml::Table) -> Result<KindFile, (String, String)> {
    let mut f = KindFile::default();
    for (k, v) in table {
        let number = || match v {
            toml::Value::Float(x) => Ok(*x as f32),
            toml::Value::Integer(i) => Ok(*i as f32),
            other => Err((k.clone(), format!("{k} must be a number, not {}", other.type_str()))),
        };
        let text = || match v {
            toml::Value::String(s) => Ok(s.clone()),
            other => Err((k.clone(), format!("{k} must be a string, not {}", other.type_str()))),
        };
        match k.as_str() {
            "hp" => f.hp = Some(number()?),
            "radius" => f.radius = Some(number()?),
            "height" => f.height = Some(number()?),
            "figure" => f.figure = Some(text()?),
            "first_state" => f.first_state = Some(text()?),
            "role" => f.role = Some(text()?),
            "title" => f.title = Some(text()?),
            "poise" => f.poise = Some(number()?),
            // Read by `kind_data` (any kind may take turns).
            "token_pool" => {
                text()?;
            }
            // Read by `register_kinds` for every kind.
            "spawn_slots" => {}
            "staggers" => match v {
                toml::Value::Boolean(b) => f.staggers = Some(*b),
                other => return Err((k.clone(), format!("staggers must be true or false, not {}", other.type_str()))),
            },
            _ => {
                return Err((
                    k.clone(),
                    format!(
                        "unknown key '{k}' (expected hp, radius, height, figure, first_state, staggers, poise, role, title, token_pool, spawn_slots, [settings])"
                    ),
                ))
            }
        }
    }
    Ok(f)
}

/// Registers every kind folder of `sources`' layers that has a `kind.toml` and is not a
/// built-in kind, so scenes can spawn it by its folder's name; registering again (hot
/// reload) replaces the definition. Returns the problems, each naming its file and line.
pub fn register_kinds(sources: &layers::Sources) -> Vec<ScriptError> {
    let (layer_dirs, _) = layers::layers(sources);
    let mut slots = BTreeMap::new();
    register_each(sources, &layer_dirs, &mut slots)
}

/// `register_kinds`, and each kind's spawn slots (`spawn_slots` in its kind.toml, merged
/// over the layers): how many enemies of it scripts may have spawned at once.
pub fn register_kinds_and_slots(sources: &layers::Sources) -> (Vec<ScriptError>, BTreeMap<String, u32>) {
    let (layer_dirs, _) = layers::layers(sources);
    let mut slots = BTreeMap::new();
    let problems = register_each(sources, &layer_dirs, &mut slots);
    (problems, slots)
}

/// A kind's `spawn_slots` (0 to MAX_SPAWN_SLOTS; the kinds together at most MAX_SPAWNED).
fn read_spawn_slots(
    kind: &str,
    merged: &MergedKindFile,
    at: &dyn Fn(&str) -> (String, usize),
    slots: &mut BTreeMap<String, u32>,
    problems: &mut Vec<ScriptError>,
) {
    use crate::game::enemy::{MAX_SPAWNED, MAX_SPAWN_SLOTS};
    let Some(v) = merged.table.get("spawn_slots") else { return };
    let (path, line) = at("spawn_slots");
    let n = match v {
        toml::Value::Integer(n) if (0..=MAX_SPAWN_SLOTS as i64).contains(n) => *n as u32,
        other => {
            problems.push(ScriptError {
                path,
                line,
                message: format!("spawn_slots must be an integer in 0..={MAX_SPAWN_SLOTS}, not {other}"),
            });
            return;
        }
    };
    let total: u32 = slots.values().sum();
    if total + n > MAX_SPAWNED {
        problems.push(ScriptError {
            path,
            line,
            message: format!("spawn_slots: the kinds together may have at most {MAX_SPAWNED} spawn slots"),
        });
        return;
    }
    if n > 0 {
        slots.insert(kind.to_string(), n);
    }
}

/// `register_kinds` for each kind folder; spawn slots go into `slots`.
fn register_each(
    sources: &layers::Sources,
    layer_dirs: &[Layer],
    slots: &mut BTreeMap<String, u32>,
) -> Vec<ScriptError> {
    let mut problems = Vec::new();
    let files = read_kind_files(&sources.root, layer_dirs, "kind.toml", &mut problems);
    for (kind, files) in files {
        let Some(merged) = merge_kind_files(&files, &mut problems) else { continue };
        let last = files.last().map(|f| f.shown.clone()).unwrap_or_default();
        let at = |key: &str| merged.origin.get(key).cloned().unwrap_or((last.clone(), 0));
        let fail = |key: &str, message: String| {
            let (path, line) = at(key);
            ScriptError { path, line, message }
        };
        if BUILT_IN.contains(&kind.as_str()) {
            if let Some(k) = merged.table.keys().find(|k| *k != "token_pool" && *k != "spawn_slots") {
                problems.push(fail(
                    k,
                    format!(
                        "'{k}': the built-in {kind}'s kind.toml may only hold token_pool, spawn_slots and [settings]"
                    ),
                ));
            }
            read_spawn_slots(&kind, &merged, &at, slots, &mut problems);
            continue;
        }
        if RESERVED.contains(&kind.as_str()) {
            problems
                .push(fail("hp", format!("'{kind}' is a built-in name; a new kind needs a folder of its own name")));
            continue;
        }
        if let Err(message) = try_intern(&kind) {
            problems.push(fail("hp", message));
            continue;
        }
        let file = match kind_file(&merged.table) {
            Ok(f) => f,
            Err((key, message)) => {
                problems.push(fail(&key, message));
                continue;
            }
        };
        let Some(hp) = file.hp else {
            problems.push(fail("hp", "hp is missing (a new kind needs its hit points)".into()));
            continue;
        };
        let radius = file.radius.unwrap_or(0.38);
        let height = file.height.unwrap_or(1.84);
        let figure = file.figure.unwrap_or_else(|| "soldier.glb".into());
        let first_state = file.first_state.unwrap_or_else(|| "idle".into());
        let role = match file.role.as_deref() {
            None | Some("none") => Ok(Role::None),
            Some("guard") => Ok(Role::Guard),
            Some("gatekeeper") => Ok(Role::Gatekeeper),
            Some("boss") => Ok(Role::Boss),
            Some(other) => Err(format!("role '{other}' (expected \"none\", \"guard\", \"gatekeeper\" or \"boss\")")),
        };
        let title = file.title.unwrap_or_else(|| kind.clone());
        let poise = file.poise.unwrap_or(0.0);
        let bad = if !(hp.is_finite() && hp > 0.0 && hp <= 100_000.0) {
            Some(("hp", format!("hp {hp} must be a number in (0, 100000]")))
        } else if !(poise.is_finite() && (0.0..=100_000.0).contains(&poise)) {
            Some(("poise", format!("poise {poise} must be a number in [0, 100000]")))
        } else if !(radius > 0.05 && radius <= 3.0 && height > 2.0 * radius && height <= 12.0) {
            Some((
                "radius",
                format!(
                    "radius {radius} and height {height} do not make a capsule (0.05 < radius <= 3, height > 2 radius, <= 12)"
                ),
            ))
        } else if !FIGURES.contains(&figure.as_str()) {
            Some(("figure", format!("figure '{figure}' (expected one of {})", FIGURES.join(", "))))
        } else if let Err(m) = try_intern(&first_state) {
            Some(("first_state", format!("first_state: {m}")))
        } else if let Err(m) = &role {
            Some(("role", m.clone()))
        } else if title.is_empty() || title.len() > MAX_NAME_BYTES {
            Some(("title", format!("title: 1 to {MAX_NAME_BYTES} bytes")))
        } else {
            None
        };
        if let Some((key, message)) = bad {
            problems.push(fail(key, message));
            continue;
        }
        let names = (try_intern(&kind), try_intern(&figure), try_intern(&first_state), try_intern(&title));
        let (Ok(name), Ok(figure), Ok(first_state), Ok(title)) = names else {
            problems.push(fail("hp", "too many names".into()));
            continue;
        };
        let def = KindDef {
            name,
            hp,
            radius,
            height,
            figure,
            first_state,
            staggers: file.staggers.unwrap_or(true),
            role: role.unwrap_or(Role::None),
            title,
            poise,
        };
        if let Err(message) = register_kind(def) {
            problems.push(fail("hp", message));
            continue;
        }
        read_spawn_slots(&kind, &merged, &at, slots, &mut problems);
    }
    problems
}
