//! Enemy attacks as data: `ai/<kind>/attacks.toml` in each script layer, one table per
//! attack. A layer's table merges over the layers below it field by field, so a mod that
//! writes only `[swipe] speed = 1.5` retunes the boss's swipe and keeps the rest of it. The
//! built-in brains read the shipped files (compiled in), so both brains play the same
//! numbers, and the numbers live in one place.
//!
//! ```toml
//! [slash]
//! clip = "attack"       # the figure's clip it plays
//! duration = 0.9        # seconds of that clip the attack lasts
//! active = [0.45, 0.62] # seconds into it when the blade can hit; before is the wind-up
//! damage = 15
//! ```
//! and optionally `speed` (1), `shape` ("front" or "around"), `reach` (1.1), `height` (1.1),
//! `radius` (0.8), `lunge` (1.2), `knockback` (0), `stagger` (true), `unblockable` (false:
//! the shield stops it; true: only a roll avoids it, and it cannot be parried), `telegraph`
//! (a sound at the start), `sound` (a sound when the window opens).

use std::collections::BTreeMap;
use std::sync::{Arc, OnceLock};

use super::combat::AttackDef;

/// A kind's attacks by name.
pub type AttackSet = BTreeMap<&'static str, AttackDef>;

/// Attacks one kind may have, and the longest an attack may last (seconds of its clip).
pub const MAX_ATTACKS: usize = 32;
pub const MAX_DURATION: f32 = 30.0;

/// The fields an attack table may hold (anything else is an error naming it).
const FIELDS: &[&str] = &[
    "clip",
    "duration",
    "active",
    "damage",
    "speed",
    "shape",
    "reach",
    "height",
    "radius",
    "lunge",
    "knockback",
    "stagger",
    "unblockable",
    "telegraph",
    "sound",
];

/// A problem in an attacks file: which file (as the caller named it), the line, what.
#[derive(Clone, Debug, PartialEq)]
pub struct AttackProblem {
    pub path: String,
    pub line: usize,
    pub message: String,
}

/// The 1-based line of byte offset `at` in `text`.
fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())].matches('\n').count() + 1
}

/// One field as a layer set it: its value, the file and the line.
#[derive(Clone, Debug)]
struct Field {
    value: toml::Value,
    path: String,
    line: usize,
}

/// One attack's table merged over the layers: where its header first was (file, line), and
/// each field as the last layer that set it had it.
type MergedAttack = ((String, usize), BTreeMap<String, Field>);

/// The attacks of one kind, merged over its layers (lowest first): each `(path, text)` is
/// one layer's `attacks.toml`. `intern` makes clip and sound names program-long (bounded).
/// Attacks with a problem are left out and the problem reported.
pub fn merge(
    layers: &[(String, String)],
    intern: &dyn Fn(&str) -> Result<&'static str, String>,
) -> (AttackSet, Vec<AttackProblem>) {
    let mut problems = Vec::new();
    let mut merged: BTreeMap<String, MergedAttack> = BTreeMap::new();
    for (path, text) in layers {
        let doc: BTreeMap<String, toml::Spanned<BTreeMap<String, toml::Spanned<toml::Value>>>> =
            match toml::from_str(text) {
                Ok(d) => d,
                Err(e) => {
                    let line = e.span().map_or(0, |s| line_of(text, s.start));
                    problems.push(AttackProblem { path: path.clone(), line, message: e.message().to_string() });
                    continue;
                }
            };
        for (name, table) in doc {
            let header = (path.clone(), line_of(text, table.span().start));
            let entry = merged.entry(name).or_insert_with(|| (header.clone(), BTreeMap::new()));
            for (key, value) in table.into_inner() {
                let line = line_of(text, value.span().start);
                entry.1.insert(key, Field { value: value.into_inner(), path: path.clone(), line });
            }
        }
    }
    let mut set = AttackSet::new();
    for (name, ((path, line), fields)) in merged {
        if set.len() >= MAX_ATTACKS {
            problems.push(AttackProblem {
                path,
                line,
                message: format!("more than {MAX_ATTACKS} attacks in one kind: '{name}' and the rest are left out"),
            });
            break;
        }
        match build(&name, &fields, intern) {
            Ok(def) => {
                set.insert(def.name, def);
            }
            Err((at, message)) => {
                let (path, line) = at.map_or((path, line), |f| (f.path.clone(), f.line));
                problems.push(AttackProblem { path, line, message: format!("attack '{name}': {message}") });
            }
        }
    }
    (set, problems)
}

type BuildError<'a> = (Option<&'a Field>, String);

/// One attack from its merged fields, checked.
fn build<'a>(
    name: &str,
    fields: &'a BTreeMap<String, Field>,
    intern: &dyn Fn(&str) -> Result<&'static str, String>,
) -> Result<AttackDef, BuildError<'a>> {
    if let Some((k, f)) = fields.iter().find(|(k, _)| !FIELDS.contains(&k.as_str())) {
        return Err((Some(f), format!("unknown field '{k}' (expected one of {})", FIELDS.join(", "))));
    }
    let number = |key: &str, default: Option<f32>, lo: f32, hi: f32| -> Result<f32, BuildError<'a>> {
        let Some(f) = fields.get(key) else {
            return default.ok_or((None, format!("'{key}' is missing")));
        };
        let v = match &f.value {
            toml::Value::Float(x) => *x as f32,
            toml::Value::Integer(i) => *i as f32,
            other => return Err((Some(f), format!("{key} must be a number, not {}", other.type_str()))),
        };
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err((Some(f), format!("{key} {v} must be a number in [{lo}, {hi}]")));
        }
        Ok(v)
    };
    let text = |key: &str| -> Result<Option<&'static str>, BuildError<'a>> {
        let Some(f) = fields.get(key) else { return Ok(None) };
        match &f.value {
            toml::Value::String(s) if s.is_empty() => Ok(None),
            toml::Value::String(s) => intern(s).map(Some).map_err(|m| (Some(f), format!("{key}: {m}"))),
            other => Err((Some(f), format!("{key} must be a string, not {}", other.type_str()))),
        }
    };
    let name = intern(name).map_err(|m| (None, m))?;
    let clip = text("clip")?.ok_or((None, "'clip' is missing".to_string()))?;
    let duration = number("duration", None, 0.01, MAX_DURATION)?;
    let window = match fields.get("active") {
        None => return Err((None, "'active' is missing (the window [start, end] when it can hit)".into())),
        Some(f) => match &f.value {
            toml::Value::Array(a) if a.len() == 2 => {
                let n = |v: &toml::Value| match v {
                    toml::Value::Float(x) => Some(*x as f32),
                    toml::Value::Integer(i) => Some(*i as f32),
                    _ => None,
                };
                match (n(&a[0]), n(&a[1])) {
                    (Some(s), Some(e)) if s.is_finite() && e.is_finite() && 0.0 <= s && s < e && e <= duration => {
                        (s, e)
                    }
                    _ => {
                        return Err((
                            Some(f),
                            format!("active must be [start, end] with 0 <= start < end <= duration ({duration})"),
                        ))
                    }
                }
            }
            _ => return Err((Some(f), "active must be two numbers, [start, end]".into())),
        },
    };
    let flag = |key: &str, default: bool| -> Result<bool, BuildError<'a>> {
        match fields.get(key) {
            None => Ok(default),
            Some(Field { value: toml::Value::Boolean(b), .. }) => Ok(*b),
            Some(f) => Err((Some(f), format!("{key} must be true or false, not {}", f.value.type_str()))),
        }
    };
    let around = match fields.get("shape") {
        None => false,
        Some(f) => match &f.value {
            toml::Value::String(s) if s == "front" => false,
            toml::Value::String(s) if s == "around" => true,
            _ => return Err((Some(f), "shape must be \"front\" or \"around\"".into())),
        },
    };
    let sound = |key: &str| -> Result<Option<&'static str>, BuildError<'a>> {
        let s = text(key)?;
        if let Some(n) = s {
            if !crate::audio::SOUNDS.contains(&n) {
                let f = fields.get(key);
                return Err((
                    f,
                    format!("{key}: no sound named '{n}' (the sounds: {})", crate::audio::SOUNDS.join(", ")),
                ));
            }
        }
        Ok(s)
    };
    Ok(AttackDef {
        name,
        clip,
        duration,
        speed: number("speed", Some(1.0), 0.05, 20.0)?,
        window,
        damage: number("damage", None, 0.0, 100_000.0)?,
        reach: number("reach", Some(1.1), 0.0, 20.0)?,
        height: number("height", Some(1.1), -5.0, 20.0)?,
        radius: number("radius", Some(0.8), 0.05, 20.0)?,
        lunge: number("lunge", Some(1.2), 0.0, 20.0)?,
        stamina: 0.0,
        around,
        knockback: number("knockback", Some(0.0), 0.0, 30.0)?,
        stagger: flag("stagger", true)?,
        unblockable: flag("unblockable", false)?,
        // Poise is the hero's: its blows wear enemies down (the hero itself has none).
        poise: 0.0,
        telegraph: sound("telegraph")?,
        sound: sound("sound")?,
    })
}

/// The shipped kinds' attack files, compiled in for the built-in brains.
const SHIPPED: &[(&str, &str)] = &[
    ("soldier", include_str!("../../scripts/ai/soldier/attacks.toml")),
    ("boss", include_str!("../../scripts/ai/boss/attacks.toml")),
    ("sentinel", include_str!("../../scripts/ai/sentinel/attacks.toml")),
];

/// The attacks the shipped files give `kind` (empty for a kind that ships none).
pub fn shipped(kind: &str) -> Arc<AttackSet> {
    static SETS: OnceLock<BTreeMap<&'static str, Arc<AttackSet>>> = OnceLock::new();
    let sets = SETS.get_or_init(|| {
        SHIPPED
            .iter()
            .map(|(kind, text)| {
                let path = format!("scripts/ai/{kind}/attacks.toml");
                let (set, problems) = merge(&[(path, text.to_string())], &super::names::try_intern);
                // The shipped files are tested (`shipped_attacks_are_valid_and_keep_their_numbers`): a problem is a bug.
                debug_assert!(problems.is_empty(), "{problems:?}");
                (*kind, Arc::new(set))
            })
            .collect()
    });
    sets.get(kind).cloned().unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn intern(s: &str) -> Result<&'static str, String> {
        crate::game::names::try_intern(s)
    }

    #[test]
    fn shipped_attacks_are_valid_and_keep_their_numbers() {
        for (kind, text) in SHIPPED {
            let (set, problems) = merge(&[(kind.to_string(), text.to_string())], &intern);
            assert!(problems.is_empty(), "{kind}: {problems:?}");
            assert!(!set.is_empty());
        }
        let slash = shipped("soldier")["slash"];
        assert_eq!((slash.clip, slash.duration, slash.window, slash.damage), ("attack", 0.9, (0.45, 0.62), 15.0));
        assert_eq!((slash.lunge, slash.reach, slash.radius, slash.speed), (1.5, 1.1, 0.8, 1.0));
        let jump = shipped("boss")["jump"];
        assert!(jump.around && jump.window == (1.28, 1.42) && jump.radius == 3.6 && jump.lunge == 0.0);
        let swipe = shipped("boss")["swipe"];
        assert_eq!((swipe.reach, swipe.height, swipe.radius, swipe.window), (2.4, 1.6, 1.9, (0.5, 0.74)));
        assert!(shipped("ghoul").is_empty());
    }

    #[test]
    fn layers_merge_field_by_field_and_problems_name_file_and_line() {
        let base = (
            "base.toml".to_string(),
            "[hit]\nclip = \"attack\"\nduration = 1\nactive = [0.2, 0.4]\ndamage = 5\n".to_string(),
        );
        let tune = (
            "mod.toml".to_string(),
            "[hit]\nspeed = 2\n\n[kick]\nclip = \"attack\"\nduration = 0.5\nactive = [0.1, 0.2]\ndamage = 3\n"
                .to_string(),
        );
        let (set, problems) = merge(&[base.clone(), tune], &intern);
        assert!(problems.is_empty(), "{problems:?}");
        assert_eq!((set["hit"].speed, set["hit"].damage), (2.0, 5.0));
        assert_eq!(set["kick"].damage, 3.0);
        let bad = ("bad.toml".to_string(), "[hit]\n\nactive = [0.5, 2.0]\n".to_string());
        let (set, problems) = merge(&[base.clone(), bad], &intern);
        assert!(set.is_empty());
        assert_eq!(problems.len(), 1);
        assert_eq!((problems[0].path.as_str(), problems[0].line), ("bad.toml", 3), "{problems:?}");
        assert!(problems[0].message.contains("0 <= start < end <= duration (1)"), "{problems:?}");
        for (text, wanted) in [
            ("[a]\nclip = \"x\"\nduration = 1\nactive = [0, 1]\ndamage = nan\n", "damage NaN"),
            ("[a]\nclip = \"x\"\nduration = 1\nactive = [0, 1]\ndamage = 1\nspeeed = 2\n", "unknown field 'speeed'"),
            ("[a]\nclip = \"x\"\nduration = 1\nactive = [0, 1]\n", "'damage' is missing"),
            (
                "[a]\nclip = \"x\"\nduration = 1\nactive = [0, 1]\ndamage = 1\nsound = \"boom\"\n",
                "no sound named 'boom'",
            ),
            ("[a]\nclip = 3\n", "clip must be a string, not integer"),
            ("[a\n", "unclosed table"),
        ] {
            let (_, problems) = merge(&[("f.toml".to_string(), text.to_string())], &intern);
            assert!(problems.len() == 1 && problems[0].message.contains(wanted), "{text}: {problems:?}");
            assert!(problems[0].line > 0, "{problems:?}");
        }
    }
}
