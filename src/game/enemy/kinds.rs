//! The kinds of enemy: the shipped ones (soldier, sentinel, boss) and those mods register,
//! with what each is to the level (its role), its hit points, capsule, figure, first state,
//! poise and the name the HUD gives it.

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Soldier,
    /// The mini-boss: the arena's way opens when it falls (the original's `FirstWinEnemy`).
    Sentinel,
    Boss,
    /// A kind a mod adds: a folder of state scripts with a `kind.toml` (script/kinds.rs); an
    /// index into the registry below.
    Custom(u16),
}

/// What a kind is to the level: a guard counts for the hall gate (it opens once every guard
/// is down), a gatekeeper for the arena's gate (it opens once every gatekeeper is down, and
/// the HUD gives it a bar), the boss waits in the arena and its death wins the game.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Guard,
    Gatekeeper,
    Boss,
    None,
}

/// What a modded kind is: its name (the folder and the scene's spawn name), hit points,
/// capsule, figure model, first state, whether hits stagger it, its role and the name the
/// HUD gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KindDef {
    pub name: &'static str,
    pub hp: f32,
    pub radius: f32,
    pub height: f32,
    pub figure: &'static str,
    pub first_state: &'static str,
    pub staggers: bool,
    pub role: Role,
    pub title: &'static str,
    /// How much of the hero's blows it takes before it reels (0: every hit staggers it).
    pub poise: f32,
}

/// Kinds the mods may register in one run (names are reused: a kind registered again, as
/// hot reload does, replaces its own entry, so nothing grows).
pub const MAX_KINDS: usize = 256;

/// The kinds mods registered (`register_kind`), by index.
fn custom_kinds() -> &'static std::sync::RwLock<Vec<KindDef>> {
    static KINDS: std::sync::OnceLock<std::sync::RwLock<Vec<KindDef>>> = std::sync::OnceLock::new();
    KINDS.get_or_init(|| std::sync::RwLock::new(Vec::new()))
}

/// Makes `def` a kind scenes can spawn; registering a name again replaces its definition in
/// place (enemies of that kind see the new one from their next tick).
pub fn register_kind(def: KindDef) -> Result<Kind, String> {
    let mut kinds = custom_kinds().write().unwrap_or_else(|p| p.into_inner());
    if let Some(i) = kinds.iter().position(|k| k.name == def.name) {
        kinds[i] = def;
        return Ok(Kind::Custom(i as u16));
    }
    if kinds.len() >= MAX_KINDS {
        return Err(format!("more than {MAX_KINDS} enemy kinds"));
    }
    kinds.push(def);
    Ok(Kind::Custom(kinds.len() as u16 - 1))
}

/// Enemies of one kind scripts may have spawned at once (`spawn_slots` in its kind.toml),
/// and of all kinds together: the level keeps a hidden figure ready for each.
pub const MAX_SPAWN_SLOTS: u32 = 16;
pub const MAX_SPAWNED: u32 = 64;

impl Kind {
    /// The kind a scene's spawn name means, if any.
    pub fn from_spawn(name: &str) -> Option<Kind> {
        match name {
            "soldier" => Some(Kind::Soldier),
            "sentinel" => Some(Kind::Sentinel),
            "boss" => Some(Kind::Boss),
            _ => {
                let kinds = custom_kinds().read().unwrap_or_else(|p| p.into_inner());
                kinds.iter().position(|k| k.name == name).map(|i| Kind::Custom(i as u16))
            }
        }
    }
    /// A modded kind's definition.
    fn def(self) -> Option<KindDef> {
        match self {
            Kind::Custom(i) => custom_kinds().read().unwrap_or_else(|p| p.into_inner()).get(i as usize).copied(),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Kind::Soldier => "soldier",
            Kind::Sentinel => "sentinel",
            Kind::Boss => "boss",
            Kind::Custom(_) => self.def().map_or("?", |d| d.name),
        }
    }
    pub fn max_hp(self) -> f32 {
        match self {
            Kind::Soldier => 60.0,
            Kind::Sentinel => 540.0,
            Kind::Boss => 1050.0,
            Kind::Custom(_) => self.def().map_or(1.0, |d| d.hp),
        }
    }
    /// Capsule (radius, height).
    pub fn capsule(self) -> (f32, f32) {
        match self {
            Kind::Soldier => (0.38, 1.84),
            Kind::Sentinel => (0.55, 2.45),
            Kind::Boss => (0.95, 4.6),
            Kind::Custom(_) => self.def().map_or((0.38, 1.84), |d| (d.radius, d.height)),
        }
    }
    pub fn first_state(self) -> &'static str {
        match self {
            Kind::Soldier | Kind::Sentinel => "idle",
            Kind::Boss => "start",
            Kind::Custom(_) => self.def().map_or("idle", |d| d.first_state),
        }
    }
    /// The figure model (in assets/models).
    pub fn figure(self) -> &'static str {
        match self {
            Kind::Soldier => "soldier.glb",
            Kind::Sentinel => "sentinel.glb",
            Kind::Boss => "boss.glb",
            Kind::Custom(_) => self.def().map_or("soldier.glb", |d| d.figure),
        }
    }
    /// A hit interrupts it (the `damage` state).
    pub fn staggers(self) -> bool {
        match self {
            Kind::Soldier | Kind::Sentinel => true,
            Kind::Boss => false,
            Kind::Custom(_) => self.def().is_some_and(|d| d.staggers),
        }
    }
    /// How much of the hero's blows (their `poise`) it takes before a hit staggers it; it
    /// comes back once it has not been hit for POISE_DELAY.
    pub fn poise(self) -> f32 {
        match self {
            Kind::Soldier => 30.0,
            Kind::Sentinel => 90.0,
            Kind::Boss => 0.0,
            Kind::Custom(_) => self.def().map_or(0.0, |d| d.poise),
        }
    }
    pub fn role(self) -> Role {
        match self {
            Kind::Soldier => Role::Guard,
            Kind::Sentinel => Role::Gatekeeper,
            Kind::Boss => Role::Boss,
            Kind::Custom(_) => self.def().map_or(Role::None, |d| d.role),
        }
    }
    /// The name the HUD shows for it (the boss's bar).
    pub fn title(self) -> &'static str {
        match self {
            Kind::Boss => BOSS_NAME,
            Kind::Sentinel => SENTINEL_NAME,
            Kind::Custom(_) => self.def().map_or("?", |d| d.title),
            Kind::Soldier => "Soldier",
        }
    }
}

/// The boss's name on its banner and bar.
pub const BOSS_NAME: &str = "Yamidama, the Gate Warden";
/// The mini-boss's name on its banner.
pub const SENTINEL_NAME: &str = "Ietsuna, the Oathbound Sentinel";
