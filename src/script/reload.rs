//! Hot reload: the state and data files that changed since the last look compiled or read
//! again, the states whose file is gone dropped (the layer below runs again), and a kind's
//! data that now fails kept as it was.

use std::path::{Path, PathBuf};

use super::layers::{self, Layer, StateFile};
use super::{kinds, relative, Runtime, StateScript};

impl Runtime {
    /// Hot reload: compiles the state files that are new or changed since the last look
    /// (files that failed before included), drops the states whose file is gone (the layer
    /// below, or the built-in state, runs again), and reads the kinds' `kind.toml` and
    /// `attacks.toml` again when one changed. A script that fails to compile keeps its
    /// previous version running; the error is recorded. Returns how many files it took in.
    pub fn reload_changed(&mut self) -> usize {
        let now = self.snapshot();
        if now == self.seen {
            return 0;
        }
        let changed = |p: &PathBuf| self.seen.get(p) != now.get(p);
        let layer_list: Vec<Layer> = self.layers.iter().map(|l| l.layer.clone()).collect();
        let (files, _) = layers::state_files(&self.root, &layer_list).unwrap_or_default();
        let to_compile: Vec<StateFile> = files.into_iter().filter(|f| changed(&f.path)).collect();
        let gone: Vec<PathBuf> = self.seen.keys().filter(|p| !now.contains_key(*p)).cloned().collect();
        let data_changed = kinds::data_files(&layer_list).iter().any(&changed) || gone.iter().any(|p| !is_lua(p));
        let mut n = 0;
        if data_changed {
            for p in kinds::register_kinds(&self.sources) {
                log::error!("{p}");
                self.push_error(p);
            }
            let (pools, pool_problems) = kinds::token_pools(&self.root, &layer_list);
            if pool_problems.is_empty() {
                self.token_pools = pools;
            }
            let (data, problems) = kinds::kind_data(&self.root, &layer_list);
            // A kind whose files now have a problem keeps what it had; the others take the
            // new data.
            let failing: Vec<String> =
                data.keys().filter(|k| problems.iter().any(|p| kinds::is_about(p, k))).cloned().collect();
            for p in problems {
                log::error!("{p} (the kind's previous data keeps running)");
                self.push_error(p);
            }
            for (kind, d) in data {
                if !failing.contains(&kind) || !self.kinds.contains_key(&kind) {
                    self.kinds.insert(kind, d);
                }
            }
            self.files.retain(|_, files| {
                files.retain(|k, _| !k.ends_with(".toml"));
                true
            });
            self.fingerprint_kind_files();
            n += 1;
            log::info!("reloaded the kinds' kind.toml and attacks.toml");
        }
        for p in &gone {
            let mut removed = Vec::new();
            for states in self.scripts.values_mut() {
                for versions in states.values_mut() {
                    let (dropped, kept): (Vec<StateScript>, Vec<StateScript>) =
                        std::mem::take(versions).into_iter().partition(|s| &s.path == p);
                    *versions = kept;
                    removed.extend(dropped);
                }
                states.retain(|_, v| !v.is_empty());
            }
            for s in removed {
                let lua = &self.layers[s.layer].sandbox.lua;
                let _ = lua.remove_registry_value(s.table);
                for (_, f) in s.timeline {
                    let _ = lua.remove_registry_value(f);
                }
                n += 1;
                log::info!("{} is gone: its state falls back to the layer below", relative(&self.root, p));
            }
            if let Some((kind, key)) = self.keys.remove(p) {
                if let Some(files) = self.files.get_mut(&kind) {
                    files.remove(&key);
                }
            }
        }
        for f in to_compile {
            match self.compile(&f) {
                Ok(()) => {
                    n += 1;
                    log::info!("reloaded {}", relative(&self.root, &f.path));
                }
                Err(e) => {
                    log::error!("{e} (the previous version, if any, keeps running)");
                    self.push_error(e);
                }
            }
        }
        self.seen = now;
        self.report = self.load_report();
        n
    }
}

fn is_lua(p: &Path) -> bool {
    p.extension().is_some_and(|e| e == "lua")
}
