//! Attack tokens: taking turns. A pool (`scripts/ai/tokens.toml`: `melee = 2`) lets at most
//! that many of its enemies attack at once; a kind joins a pool with `token_pool = "melee"`
//! in its `kind.toml`. An enemy of a pool starts an attack only holding a token (its
//! `attack` takes one when free and otherwise does not start), so no script can put more
//! attackers on the hero than the budget. The engine gives a token back when its holder has
//! not attacked for `IDLE_RELEASE` seconds, dies, despawns, or its script is switched off;
//! a script may give it back sooner (`self:release_token()`).

use std::collections::BTreeMap;

/// Seconds a holder may go without attacking before its token goes back (it took one to
/// swing next tick; a token nobody swings with must not block the others).
pub const IDLE_RELEASE: f32 = 1.5;
/// Pools one game may have, and the largest budget.
pub const MAX_POOLS: usize = 32;
pub const MAX_BUDGET: u32 = 1000;

/// The shipped pools (the built-in brains use them; scripts layer theirs over them).
pub const SHIPPED: &str = include_str!("../../scripts/ai/tokens.toml");

/// Every pool's budget, and who holds its tokens now (enemy ids, in the order they took them).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tokens {
    pub budgets: BTreeMap<&'static str, u32>,
    pub held: BTreeMap<&'static str, Vec<u32>>,
}

impl Tokens {
    pub fn new(budgets: BTreeMap<&'static str, u32>) -> Tokens {
        Tokens { budgets, held: BTreeMap::new() }
    }

    /// Takes a token of `pool` for `id` if one is free; an unknown pool has none.
    pub fn take(&mut self, pool: &'static str, id: u32) -> bool {
        let budget = self.budgets.get(pool).copied().unwrap_or(0);
        let held = self.held.entry(pool).or_default();
        if held.contains(&id) {
            return true;
        }
        if (held.len() as u32) < budget {
            held.push(id);
            true
        } else {
            false
        }
    }

    pub fn give_back(&mut self, pool: &'static str, id: u32) {
        if let Some(h) = self.held.get_mut(pool) {
            h.retain(|x| *x != id);
        }
    }

    /// Puts `id`'s holding back to `holding` (a failed script call's changes undone: a call
    /// only ever takes or gives back its own enemy's token).
    pub fn restore(&mut self, id: u32, holding: Option<&'static str>) {
        for held in self.held.values_mut() {
            held.retain(|x| *x != id);
        }
        if let Some(pool) = holding {
            self.held.entry(pool).or_default().push(id);
        }
    }

    /// Tokens of `pool` in use, and its budget.
    pub fn usage(&self, pool: &str) -> (u32, u32) {
        let used = self.held.get(pool).map_or(0, |h| h.len() as u32);
        (used, self.budgets.get(pool).copied().unwrap_or(0))
    }

    /// New budgets (a hot reload): holders keep their tokens; a pool now smaller lets no one
    /// new in until enough have given theirs back.
    pub fn set_budgets(&mut self, budgets: BTreeMap<&'static str, u32>) {
        self.budgets = budgets;
    }

    /// `set_budgets` when `budgets` differ from the ones in force (no copy when they do not:
    /// the world asks every tick).
    pub fn follow_budgets(&mut self, budgets: &BTreeMap<&'static str, u32>) {
        if self.budgets != *budgets {
            self.budgets.clone_from(budgets);
        }
    }
}

/// A problem in a tokens.toml: the line and what is wrong.
pub type TokenProblem = (usize, String);

/// Parses a tokens.toml (`pool = budget` lines) over `into` (a lower layer's pools), key by
/// key; `intern` makes the pools' names static.
pub fn parse(
    text: &str,
    into: &mut BTreeMap<&'static str, u32>,
    intern: &dyn Fn(&str) -> Result<&'static str, String>,
) -> Vec<TokenProblem> {
    let mut problems = Vec::new();
    let table: toml::Table = match toml::from_str(text) {
        Ok(t) => t,
        Err(e) => {
            let line = e.span().map_or(0, |s| text[..s.start].matches('\n').count() + 1);
            return vec![(line, e.message().to_string())];
        }
    };
    for (k, v) in table {
        let line = text
            .lines()
            .position(|l| l.trim_start().strip_prefix(k.as_str()).is_some_and(|r| r.trim_start().starts_with('=')))
            .map_or(0, |i| i + 1);
        let budget = match v {
            toml::Value::Integer(n) if (0..=MAX_BUDGET as i64).contains(&n) => n as u32,
            other => {
                problems.push((line, format!("{k}: a pool's budget is an integer in 0..={MAX_BUDGET}, not {other}")));
                continue;
            }
        };
        if !into.contains_key(k.as_str()) && into.len() >= MAX_POOLS {
            problems.push((line, format!("more than {MAX_POOLS} token pools")));
            continue;
        }
        match intern(&k) {
            Ok(name) => {
                into.insert(name, budget);
            }
            Err(m) => problems.push((line, format!("{k}: {m}"))),
        }
    }
    problems
}

/// The pool a built-in kind joins in its shipped kind.toml (the built-in brains' view; the
/// scripts' layered kind.toml decides when scripts run).
pub fn shipped_pool(kind: &str) -> Option<&'static str> {
    let text = match kind {
        "soldier" => include_str!("../../scripts/ai/soldier/kind.toml"),
        _ => return None,
    };
    let table: toml::Table = toml::from_str(text).ok()?;
    let name = table.get("token_pool")?.as_str()?;
    super::names::try_intern(name).ok()
}

/// The shipped pools (parsed once: the built-in brains ask every tick).
pub fn shipped() -> BTreeMap<&'static str, u32> {
    static POOLS: std::sync::OnceLock<BTreeMap<&'static str, u32>> = std::sync::OnceLock::new();
    POOLS
        .get_or_init(|| {
            let mut pools = BTreeMap::new();
            let intern = |s: &str| super::names::try_intern(s);
            let problems = parse(SHIPPED, &mut pools, &intern);
            debug_assert!(problems.is_empty(), "scripts/ai/tokens.toml: {problems:?}");
            pools
        })
        .clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pool_lets_its_budget_in_and_no_more() {
        let mut t = Tokens::new([("melee", 2)].into_iter().collect());
        assert!(t.take("melee", 1) && t.take("melee", 2) && t.take("melee", 1));
        assert!(!t.take("melee", 3));
        t.give_back("melee", 1);
        assert!(t.take("melee", 3));
        assert_eq!(t.usage("melee"), (2, 2));
        assert!(!t.take("ranged", 4), "an unknown pool has no tokens");
    }

    #[test]
    fn token_files_merge_and_name_bad_lines() {
        let leak = |s: &str| Ok::<&'static str, String>(Box::leak(s.to_string().into_boxed_str()) as &'static str);
        let mut pools = BTreeMap::new();
        assert!(parse("melee = 2\nboss = 1\n", &mut pools, &leak).is_empty());
        let problems = parse("melee = 3\n\nboss = -1\n", &mut pools, &leak);
        assert_eq!(pools.get("melee"), Some(&3));
        assert_eq!(pools.get("boss"), Some(&1));
        assert_eq!(problems.len(), 1);
        assert_eq!(problems[0].0, 3, "{problems:?}");
        assert_eq!(parse("melee = ", &mut pools, &leak)[0].0, 1);
        assert!(!shipped().is_empty());
    }
}
