//! Shader hot reload: a thread watches the GLSL sources (`shaders_glsl/`, includes too), and
//! when a file changes recompiles every shader that uses it with the build's own compiler
//! settings (`crate::shader_compile`) and checks the new SPIR-V against the layout of every
//! pass that runs it. The window (or `render --watch`) takes the results between two frames:
//! `apply` hands the good ones to the renderer, which swaps the pipelines of the passes that use
//! them; a shader that fails to compile or to fit its layout keeps its old pipeline, and the
//! error (`path:line: error: ...`) stays on screen and in the log until the file is fixed.
//!
//! Polling (every `POLL`) rather than file-system notifications: 50 files cost nothing to
//! stat, it works the same on every platform and file system, and editors that save through
//! a rename are seen like any other.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime};

use anyhow::{bail, Context as _, Result};

use crate::render::Renderer;
use crate::shader_compile::{self, IncludePath, Resolved, MAX_INCLUDE_DEPTH};
use crate::vk::pipeline::PipelineLayoutDesc;

/// Folders nest at most this deep under the watched one.
const MAX_FOLDER_DEPTH: usize = 8;
/// How often the sources are looked at.
const POLL: Duration = Duration::from_millis(100);
/// How long a change must be quiet before it is compiled (an editor writing a file in pieces,
/// or saving several at once).
const SETTLE: Duration = Duration::from_millis(30);

/// What one round of changes gave.
#[derive(Debug, Default)]
pub struct Batch {
    /// When the change was first seen (at most `POLL` and `SETTLE` after the save).
    pub seen_at: Option<Instant>,
    /// When the newest changed file was written (its modification time).
    pub saved_at: Option<SystemTime>,
    /// The changed files, relative to the watched folder.
    pub changed: Vec<String>,
    /// Shaders that compiled and fit their layouts: (name under `shaders_glsl/`, SPIR-V).
    pub compiled: Vec<(String, Vec<u32>)>,
    /// Shaders that did not, with the messages (`path:line: error: ...` lines).
    pub failed: Vec<(String, String)>,
    /// Compiling and checking took this long.
    pub compile_ms: f64,
}

impl Batch {
    fn merge(&mut self, later: Batch) {
        self.seen_at = self.seen_at.or(later.seen_at);
        self.saved_at = self.saved_at.or(later.saved_at);
        self.changed.extend(later.changed);
        for (name, code) in later.compiled {
            self.failed.retain(|(n, _)| *n != name);
            self.compiled.retain(|(n, _)| *n != name);
            self.compiled.push((name, code));
        }
        for (name, error) in later.failed {
            self.compiled.retain(|(n, _)| *n != name);
            self.failed.retain(|(n, _)| *n != name);
            self.failed.push((name, error));
        }
        self.compile_ms += later.compile_ms;
    }
}

/// The watching thread and what it has found; dropping it stops the thread.
pub struct ShaderWatcher {
    results: Receiver<Batch>,
    stop: Arc<AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
    pub dir: PathBuf,
    /// The shaders whose last change did not compile or fit, with the error: what the screen
    /// shows until they are fixed.
    errors: BTreeMap<String, String>,
    /// The watching thread ended (it cannot start the compiler, or it panicked): why.
    pub stopped: Option<String>,
}

/// What `ShaderWatcher::apply` did.
#[derive(Debug, Default)]
pub struct Applied {
    /// The shaders now drawn with their new code.
    pub shaders: Vec<String>,
    /// The passes whose pipelines were remade.
    pub passes: Vec<&'static str>,
    /// From the save (the file's modification time) to the new pipelines being in place.
    pub saved_to_swapped_ms: Option<f64>,
    pub compile_ms: f64,
    /// Any errors of this round (also kept in `errors()`).
    pub errors: Vec<String>,
}

impl ShaderWatcher {
    /// Starts watching `dir` (a `shaders_glsl` folder: its `include/` subfolder is on the
    /// include path, as for the build).
    pub fn start(dir: &Path) -> Result<ShaderWatcher> {
        if !dir.join("include").is_dir() {
            bail!(
                "{}: not a shader source folder (it has no include/ folder); set shader_dir=PATH to the project's shaders_glsl",
                dir.display()
            );
        }
        let dir = dir.canonicalize().with_context(|| format!("{}", dir.display()))?;
        let (send, results) = mpsc::channel();
        let stop = Arc::new(AtomicBool::new(false));
        let mut state = WatchState::new(dir.clone());
        let stopping = stop.clone();
        let thread = std::thread::Builder::new()
            .name("shader watch".into())
            .spawn(move || {
                // A panic (in shaderc, say) ends the thread; the watcher then reports it stopped.
                let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| state.run(&send, &stopping)));
            })
            .context("starting the shader watch thread")?;
        log::info!("shader reload: watching {}", dir.display());
        Ok(ShaderWatcher { results, stop, thread: Some(thread), dir, errors: BTreeMap::new(), stopped: None })
    }

    /// Everything found since the last call, merged; None when nothing changed (or the thread
    /// has stopped: `stopped` then says why, and the screen shows it).
    pub fn poll(&mut self) -> Option<Batch> {
        let mut batch: Option<Batch> = None;
        loop {
            match self.results.try_recv() {
                Ok(b) => match &mut batch {
                    Some(first) => first.merge(b),
                    None => batch = Some(b),
                },
                Err(mpsc::TryRecvError::Empty) => break,
                Err(mpsc::TryRecvError::Disconnected) => {
                    self.thread_ended();
                    break;
                }
            }
        }
        batch
    }

    /// Blocks until something changed (or `timeout` passed): `render --watch` between frames.
    /// An error once the thread has stopped.
    pub fn wait(&mut self, timeout: Duration) -> Result<Option<Batch>> {
        match self.results.recv_timeout(timeout) {
            Ok(mut batch) => {
                if let Some(more) = self.poll() {
                    batch.merge(more);
                }
                Ok(Some(batch))
            }
            Err(mpsc::RecvTimeoutError::Timeout) => Ok(None),
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                self.thread_ended();
                bail!("{}", self.stopped.clone().unwrap_or_default())
            }
        }
    }

    fn thread_ended(&mut self) {
        if self.stopped.is_none() {
            let why = "shader reload stopped: the watching thread ended (see the log above); restart to reload again";
            log::error!("{why}");
            self.stopped = Some(why.to_string());
            self.errors.insert(String::new(), why.to_string());
        }
    }

    /// Takes a batch: the shaders that compiled replace the running ones and the renderer
    /// remakes the pipelines that use them (between two frames: call this before recording
    /// the next). When the renderer cannot make them, the old code and pipelines stay.
    pub fn apply(&mut self, batch: Batch, renderer: &mut Renderer) -> Applied {
        let mut applied = Applied { compile_ms: batch.compile_ms, ..Default::default() };
        for (name, error) in batch.failed {
            log::error!("shader reload: {name} kept its old pipeline:\n{error}");
            applied.errors.push(error.clone());
            self.errors.insert(name, error);
        }
        if batch.compiled.is_empty() {
            return applied;
        }
        let names: Vec<String> = batch.compiled.iter().map(|(n, _)| n.clone()).collect();
        let previous: Vec<(String, _)> = batch
            .compiled
            .into_iter()
            .map(|(name, code)| (name.clone(), crate::shaders::replace(&name, code)))
            .collect();
        match renderer.reload_shaders(&names) {
            Ok(passes) => {
                for name in &names {
                    self.errors.remove(name);
                }
                if passes.is_empty() {
                    // Checked code for a pass this frame does not have (FXAA off, say): kept,
                    // so that a renderer that has the pass (a knob changed) draws with it.
                    log::info!(
                        "shader reload: {}: no pass of this frame runs it; kept for when one does",
                        names.join(", ")
                    );
                    return applied;
                }
                applied.saved_to_swapped_ms = batch.saved_at.map(ms_since);
                log::info!(
                    "shader reload: {} -> {} remade, {:.0} ms after the save ({:.0} ms compiling)",
                    names.join(", "),
                    passes.join(", "),
                    applied.saved_to_swapped_ms.unwrap_or_default(),
                    applied.compile_ms
                );
                applied.passes = passes;
                applied.shaders = names;
            }
            Err(e) => {
                for (name, code) in previous {
                    crate::shaders::restore(&name, code);
                }
                let error =
                    format!("{}: the new pipelines could not be made ({e}); the old ones are kept", names.join(", "));
                log::error!("shader reload: {error}");
                for name in names {
                    self.errors.insert(name, error.clone());
                }
                applied.errors.push(error);
            }
        }
        applied
    }

    /// The errors on screen now: each failing shader's message lines, paths from the watched
    /// folder's name on (`shaders_glsl/include/brdf.glsl:10: error: ...`; the log has them whole).
    pub fn error_lines(&self) -> Vec<String> {
        let mut lines = Vec::new();
        let prefix = self.dir.parent().map(|p| format!("{}/", p.display()));
        for error in self.errors.values() {
            let shown = |l: &str| match &prefix {
                Some(p) => l.replace(p.as_str(), ""),
                None => l.to_string(),
            };
            // A broken include fails every shader including it with the same lines: once each.
            for line in error.lines().filter(|l| !l.trim().is_empty()).map(shown) {
                if !lines.contains(&line) {
                    lines.push(line);
                }
            }
        }
        lines
    }
}

impl Drop for ShaderWatcher {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Release);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// A file's identity for change detection.
type Stamp = (SystemTime, u64);

/// The watching thread's own state.
struct WatchState {
    dir: PathBuf,
    includes: IncludePath,
    stamps: BTreeMap<PathBuf, Stamp>,
    /// Each stage file's includes, as last resolved (the file itself included).
    deps: BTreeMap<PathBuf, BTreeSet<PathBuf>>,
}

impl WatchState {
    fn new(dir: PathBuf) -> WatchState {
        let includes = IncludePath {
            dirs: vec![dir.join("include")],
            generated: vec![("shared_constants.glsl".into(), crate::shaders::GENERATED_CONSTANTS.into())],
        };
        let stamps = scan(&dir);
        let mut state = WatchState { dir, includes, stamps, deps: BTreeMap::new() };
        let stages: Vec<PathBuf> =
            state.stamps.keys().filter(|p| shader_compile::stage_of(p).is_some()).cloned().collect();
        for stage in stages {
            let deps = state.textual_includes(&stage);
            state.deps.insert(stage, deps);
        }
        state
    }

    fn run(&mut self, send: &Sender<Batch>, stop: &AtomicBool) {
        let compiler = match shaderc::Compiler::new() {
            Ok(c) => c,
            Err(e) => {
                let failed = vec![("shaderc".to_string(), format!("the shader compiler could not be created: {e}"))];
                let _ = send.send(Batch { failed, ..Default::default() });
                return;
            }
        };
        while !stop.load(Ordering::Acquire) {
            std::thread::sleep(POLL);
            let mut now = scan(&self.dir);
            if now == self.stamps {
                continue;
            }
            let seen_at = Instant::now();
            // Let a save finish (several files, or one written in pieces).
            while !stop.load(Ordering::Acquire) {
                std::thread::sleep(SETTLE);
                let again = scan(&self.dir);
                if again == now {
                    break;
                }
                now = again;
            }
            let changed: BTreeSet<PathBuf> = now
                .iter()
                .filter(|(p, s)| self.stamps.get(*p) != Some(s))
                .map(|(p, _)| p.clone())
                .chain(self.stamps.keys().filter(|p| !now.contains_key(*p)).cloned())
                .collect();
            let saved_at = changed.iter().filter_map(|p| now.get(p)).map(|s| s.0).max();
            self.stamps = now;
            let t0 = Instant::now();
            let mut batch = self.compile_affected(&compiler, &changed);
            batch.seen_at = Some(seen_at);
            batch.saved_at = saved_at;
            batch.compile_ms = t0.elapsed().as_secs_f64() * 1e3;
            if send.send(batch).is_err() {
                return; // the watcher is gone
            }
        }
    }

    fn name_of(&self, path: &Path) -> String {
        path.strip_prefix(&self.dir).unwrap_or(path).to_string_lossy().replace('\\', "/")
    }

    /// Recompiles every stage file among `changed` or including one of them.
    fn compile_affected(&mut self, compiler: &shaderc::Compiler, changed: &BTreeSet<PathBuf>) -> Batch {
        let mut batch = Batch { changed: changed.iter().map(|p| self.name_of(p)).collect(), ..Default::default() };
        let affected: Vec<PathBuf> = self
            .deps
            .iter()
            .filter(|(stage, deps)| changed.contains(*stage) || deps.iter().any(|d| changed.contains(d)))
            .map(|(stage, _)| stage.clone())
            .chain(
                changed
                    .iter()
                    .filter(|p| shader_compile::stage_of(p).is_some() && !self.deps.contains_key(*p))
                    .cloned(),
            )
            .collect();
        for stage in affected {
            let name = self.name_of(&stage);
            if !stage.exists() {
                self.deps.remove(&stage);
                if crate::shaders::get(&name).is_some() {
                    let error = format!("{}: the file is gone; its pass keeps the shader it had", stage.display());
                    batch.failed.push((name, error));
                }
                continue;
            }
            let layouts = layouts_running(&name);
            if crate::shaders::get(&name).is_none() || layouts.is_empty() {
                // A new file, or a shader no pass of the frame runs (the shader unit tests):
                // nothing to swap.
                log::info!("shader reload: {name} changed, but no pass runs it: not reloaded");
                continue;
            }
            match shader_compile::compile(compiler, &stage, &self.includes, cfg!(debug_assertions)) {
                Ok(compiled) => {
                    self.deps.insert(
                        stage.clone(),
                        compiled.files.iter().map(|f| f.canonicalize().unwrap_or(f.clone())).collect(),
                    );
                    match check_layouts(&name, &compiled.spirv, &layouts) {
                        Ok(()) => batch.compiled.push((name, compiled.spirv)),
                        Err(e) => batch.failed.push((
                            name,
                            format!("{}: error: the shader does not fit its pass's layout: {e}", stage.display()),
                        )),
                    }
                }
                Err(e) => {
                    // Keep watching what it included before, and whatever it names now.
                    let deps = self.textual_includes(&stage);
                    self.deps.entry(stage.clone()).or_default().extend(deps);
                    batch.failed.push((name, e));
                }
            }
        }
        batch
    }

    /// The files a stage includes, from its `#include` lines (resolved by the compiler's
    /// rules), before it has been compiled here; the file itself included.
    fn textual_includes(&self, stage: &Path) -> BTreeSet<PathBuf> {
        let mut found = BTreeSet::from([stage.to_path_buf()]);
        let mut todo = vec![(stage.to_path_buf(), 0)];
        while let Some((file, depth)) = todo.pop() {
            let Ok(text) = std::fs::read_to_string(&file) else { continue };
            for line in text.lines() {
                let Some(rest) = line.trim_start().strip_prefix("#include") else { continue };
                let Some(requested) = rest.trim().strip_prefix('"').and_then(|r| r.split('"').next()) else {
                    continue;
                };
                if let Ok(Resolved::File(path, _)) = self.includes.resolve(requested, &file) {
                    let path = path.canonicalize().unwrap_or(path);
                    if found.insert(path.clone()) && depth < MAX_INCLUDE_DEPTH {
                        todo.push((path, depth + 1));
                    }
                }
            }
        }
        found
    }
}

/// Every file under `dir` with its modification time and size.
fn scan(dir: &Path) -> BTreeMap<PathBuf, Stamp> {
    let mut out = BTreeMap::new();
    let mut todo = vec![(dir.to_path_buf(), 0)];
    while let Some((d, depth)) = todo.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        for entry in entries.flatten() {
            let path = entry.path();
            // Through symbolic links: a linked include folder or file is watched like any.
            let Ok(meta) = std::fs::metadata(&path) else { continue };
            if meta.is_dir() {
                // Bounded: a link to a folder above would otherwise be followed for ever.
                if depth < MAX_FOLDER_DEPTH {
                    todo.push((path, depth + 1));
                }
            } else if let Ok(modified) = meta.modified() {
                out.insert(path, (modified, meta.len()));
            }
        }
    }
    out
}

/// The layouts of the passes (and the environment's frame) that run shader `name`.
fn layouts_running(name: &str) -> Vec<&'static PipelineLayoutDesc> {
    crate::render::passes::all_pipeline_layouts().into_iter().filter(|l| l.shaders.contains(&name)).collect()
}

/// Whether new SPIR-V fits every layout that runs it, and keeps the inputs and outputs and the
/// workgroup size of the shader that shipped: the pipelines' vertex input state and
/// attachments were made for those (a vertex input or colour output added by an edit would be
/// read from nothing), and the dispatches count workgroups of that size.
fn check_layouts(name: &str, spirv: &[u32], layouts: &[&PipelineLayoutDesc]) -> Result<(), String> {
    use crate::vk::reflect::reflect;
    let reflection = reflect(spirv)?;
    for layout in layouts {
        layout.check_shader(name, &reflection).map_err(|e| e.to_string())?;
    }
    let shipped = crate::vk::pipeline::embedded_spirv(name).and_then(|code| reflect(&code).ok());
    if let Some(shipped) = shipped {
        if shipped.stage != reflection.stage {
            return Err(format!("{name} is a {:?} shader now, a {:?} shader before", reflection.stage, shipped.stage));
        }
        if shipped.local_size != reflection.local_size {
            return Err(format!(
                "{name}'s workgroup size changed to {:?}: its dispatches are counted for {:?}",
                reflection.local_size, shipped.local_size
            ));
        }
        if shipped.interface != reflection.interface {
            let list = |r: &crate::vk::reflect::Reflection| {
                let each = r
                    .interface
                    .iter()
                    .map(|v| format!("{} {} {}", if v.output { "out" } else { "in" }, v.location, v.shape));
                each.collect::<Vec<_>>().join(", ")
            };
            return Err(format!(
                "{name}'s inputs and outputs changed: [{}], where its pipeline was made for [{}]",
                list(&reflection),
                list(&shipped)
            ));
        }
    }
    Ok(())
}

/// Milliseconds from `t` (a file's modification time) to now; 0 if the clock says it is later.
pub fn ms_since(t: SystemTime) -> f64 {
    SystemTime::now().duration_since(t).map_or(0.0, |d| d.as_secs_f64() * 1e3)
}

/// Where hot reload looks: `shader_dir` when set, else the folder the binary was built from.
pub fn source_dir(setting: Option<&Path>) -> PathBuf {
    setting.map(Path::to_path_buf).unwrap_or_else(crate::shaders::default_source_dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A copy of the project's shaders in a folder of its own.
    fn copy_of_shaders(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("yamidama-watch-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut todo = vec![(crate::shaders::default_source_dir(), dir.clone())];
        while let Some((from, to)) = todo.pop() {
            std::fs::create_dir_all(&to).unwrap();
            for e in std::fs::read_dir(&from).unwrap().flatten() {
                if e.file_type().unwrap().is_dir() {
                    todo.push((e.path(), to.join(e.file_name())));
                } else {
                    std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
                }
            }
        }
        dir.canonicalize().unwrap()
    }

    #[test]
    fn a_later_round_overrides_an_earlier_one_per_shader() {
        let mut first = Batch { failed: vec![("a".into(), "a: error".into())], ..Default::default() };
        first.compiled.push(("b".into(), vec![1]));
        let later = Batch {
            compiled: vec![("a".into(), vec![2])],
            failed: vec![("b".into(), "b: error".into())],
            ..Default::default()
        };
        first.merge(later);
        assert_eq!(first.compiled, vec![("a".to_string(), vec![2])]);
        assert_eq!(first.failed, vec![("b".to_string(), "b: error".to_string())]);
    }

    #[test]
    fn an_include_change_recompiles_exactly_the_shaders_that_include_it() {
        let dir = copy_of_shaders("includes");
        let mut state = WatchState::new(dir.clone());
        let lighting = dir.join("deferred/lighting.comp");
        let brdf = dir.join("include/brdf.glsl");
        // Read from the #include lines before anything is compiled, through nested includes.
        assert!(state.deps[&lighting].contains(&brdf));
        let fxaa = dir.join("post/fxaa.frag");
        assert!(!state.deps[&fxaa].contains(&brdf), "fxaa does not include the BRDF");

        let compiler = shaderc::Compiler::new().unwrap();
        let batch = state.compile_affected(&compiler, &BTreeSet::from([brdf.clone()]));
        let names: Vec<&str> = batch.compiled.iter().map(|(n, _)| n.as_str()).collect();
        assert!(names.contains(&"deferred/lighting.comp"), "{names:?}");
        assert!(!names.contains(&"post/fxaa.frag"), "{names:?}");
        assert!(batch.failed.is_empty(), "{:?}", batch.failed);
        // The shader unit tests include it too, but no pass runs them: not offered for reload.
        assert!(names.iter().all(|n| !n.starts_with("tests/")), "{names:?}");
        // What the compiler resolved replaces the textual guess.
        assert!(state.deps[&lighting].contains(&brdf));

        // A broken include: every shader including it fails, with the include's line.
        std::fs::write(&brdf, "#error broken on purpose\n").unwrap();
        let batch = state.compile_affected(&compiler, &BTreeSet::from([brdf.clone()]));
        assert!(batch.compiled.is_empty());
        let lighting_error = batch.failed.iter().find(|(n, _)| n == "deferred/lighting.comp").expect("lighting failed");
        assert!(lighting_error.1.contains("brdf.glsl:1: error"), "{}", lighting_error.1);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// Saves `file` of a fresh copy with `from` replaced by `to`, recompiles what that touches,
    /// and returns the one refusal (name, error); panics if the edit was accepted.
    fn refusal_of(tag: &str, file: &str, from: &str, to: &str) -> (String, String) {
        let dir = copy_of_shaders(tag);
        let mut state = WatchState::new(dir.clone());
        let path = dir.join(file);
        let text = std::fs::read_to_string(&path).unwrap();
        let edited = text.replacen(from, to, 1);
        assert_ne!(edited, text, "{file} has no '{from}': update the test");
        std::fs::write(&path, edited).unwrap();
        let compiler = shaderc::Compiler::new().unwrap();
        let batch = state.compile_affected(&compiler, &BTreeSet::from([path]));
        let _ = std::fs::remove_dir_all(&dir);
        assert!(batch.compiled.is_empty(), "accepted: {:?}", batch.compiled.iter().map(|c| &c.0).collect::<Vec<_>>());
        assert_eq!(batch.failed.len(), 1, "{:?}", batch.failed);
        batch.failed.into_iter().next().unwrap()
    }

    #[test]
    fn a_shader_that_does_not_fit_its_layout_is_refused_with_the_reason() {
        let (name, error) = refusal_of("layout", "post/tonemap.frag", "binding = 0", "binding = 7");
        assert_eq!(name, "post/tonemap.frag");
        assert!(error.contains("does not fit") && error.contains("binding 7"), "{error}");
    }

    #[test]
    fn a_compute_shader_whose_workgroup_size_changed_is_refused() {
        let (_, error) = refusal_of("local-size", "post/bloom.comp", "local_size_x = 8,", "local_size_x = 4,");
        assert!(error.contains("workgroup size changed"), "{error}");
    }

    #[test]
    fn an_input_made_flat_is_refused_as_a_changed_interface() {
        let (_, error) = refusal_of(
            "flat",
            "post/overlay.frag",
            "layout(location = 1) in vec4",
            "layout(location = 1) flat in vec4",
        );
        assert!(error.contains("inputs and outputs changed") && error.contains("flat"), "{error}");
    }

    #[test]
    fn a_folder_that_is_not_a_shader_tree_is_refused() {
        let e = ShaderWatcher::start(Path::new("/")).err().expect("refused").to_string();
        assert!(e.contains("not a shader source folder"), "{e}");
    }
}
