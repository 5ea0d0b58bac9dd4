//! Compiling one GLSL shader to SPIR-V: the compiler options and the include rules, shared by
//! build.rs (which compiles every shader and embeds it in the binary, through `#[path]`) and
//! shader hot reload (which recompiles edited ones while the game runs), so that both make the
//! same SPIR-V from the same source. Only `std` and `shaderc` here: build.rs compiles this file
//! on its own.

use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// The file extensions that are shader stages; every other file is an include.
pub const STAGES: &[(&str, shaderc::ShaderKind)] = &[
    ("vert", shaderc::ShaderKind::Vertex),
    ("frag", shaderc::ShaderKind::Fragment),
    ("comp", shaderc::ShaderKind::Compute),
];

/// The stage of a shader file by its extension; None for includes and other files.
pub fn stage_of(path: &Path) -> Option<shaderc::ShaderKind> {
    let ext = path.extension().and_then(|e| e.to_str())?;
    STAGES.iter().find(|(e, _)| *e == ext).map(|(_, k)| *k)
}

/// Includes nest at most this deep: a file that includes itself without a guard is an error,
/// not a hang.
pub const MAX_INCLUDE_DEPTH: usize = 32;

/// Where `#include "x"` looks: the including file's folder first, then `dirs` in order, then
/// `generated` (files given by content: the constants header generated from Rust, which a
/// running binary carries instead of a folder).
#[derive(Clone, Debug, Default)]
pub struct IncludePath {
    pub dirs: Vec<PathBuf>,
    /// (name as included, content)
    pub generated: Vec<(String, String)>,
}

/// What an include resolved to: a file, or a generated header.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Resolved {
    File(PathBuf, String),
    Generated(String, String),
}

impl IncludePath {
    /// Resolves `requested` as included from the file `includer` (a path), by the rules above.
    pub fn resolve(&self, requested: &str, includer: &Path) -> Result<Resolved, String> {
        let includer_dir = includer.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut looked = vec![includer_dir.display().to_string()];
        for dir in std::iter::once(&includer_dir).chain(&self.dirs) {
            let candidate = dir.join(requested);
            if let Ok(content) = std::fs::read_to_string(&candidate) {
                return Ok(Resolved::File(candidate, content));
            }
        }
        looked.extend(self.dirs.iter().map(|d| d.display().to_string()));
        if let Some((name, content)) = self.generated.iter().find(|(n, _)| n == requested) {
            return Ok(Resolved::Generated(name.clone(), content.clone()));
        }
        Err(format!("cannot find include \"{requested}\" (looked in {})", looked.join(", ")))
    }
}

/// A compiled shader and the files it was made from.
#[derive(Debug)]
pub struct Compiled {
    pub spirv: Vec<u32>,
    /// The shader's own file and every file it included, as resolved.
    pub files: Vec<PathBuf>,
}

/// Compiles the stage file `path` with the project's options: Vulkan 1.2, SPIR-V 1.5, warnings
/// as errors, optimised for performance in every profile (the tests validate the SPIR-V that
/// ships: an unoptimised build once hid an interface mismatch the optimiser exposed), with
/// debug information (names and source lines for RenderDoc) when `debug_info`. A failure is
/// shaderc's message, whose lines read `path:line: error: ...`.
pub fn compile(
    compiler: &shaderc::Compiler,
    path: &Path,
    includes: &IncludePath,
    debug_info: bool,
) -> Result<Compiled, String> {
    let kind = stage_of(path).ok_or_else(|| format!("{}: not a shader stage (.vert, .frag, .comp)", path.display()))?;
    let source = std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let mut options = shaderc::CompileOptions::new().map_err(|e| format!("shaderc options: {e}"))?;
    options.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_2 as u32);
    options.set_target_spirv(shaderc::SpirvVersion::V1_5);
    options.set_source_language(shaderc::SourceLanguage::GLSL);
    options.set_warnings_as_errors();
    options.set_optimization_level(shaderc::OptimizationLevel::Performance);
    if debug_info {
        options.set_generate_debug_info();
    }
    let files = Rc::new(RefCell::new(vec![path.to_path_buf()]));
    let seen = files.clone();
    options.set_include_callback(move |requested, _ty, includer, depth| {
        if depth > MAX_INCLUDE_DEPTH {
            return Err(format!("includes nest deeper than {MAX_INCLUDE_DEPTH} (a file including itself?)"));
        }
        match includes.resolve(requested, Path::new(includer))? {
            Resolved::File(path, content) => {
                let resolved_name = path.to_string_lossy().into_owned();
                seen.borrow_mut().push(path);
                Ok(shaderc::ResolvedInclude { resolved_name, content })
            }
            Resolved::Generated(name, content) => Ok(shaderc::ResolvedInclude { resolved_name: name, content }),
        }
    });
    let display_name = path.to_string_lossy();
    let artifact =
        compiler.compile_into_spirv(&source, kind, &display_name, "main", Some(&options)).map_err(|e| match e {
            // Without shaderc's "compilation error:" heading: the lines themselves say it.
            shaderc::Error::CompilationError(_, message) => message.trim_end().to_string(),
            other => other.to_string(),
        })?;
    drop(options);
    let mut files = Rc::try_unwrap(files).map(RefCell::into_inner).unwrap_or_else(|rc| rc.borrow().clone());
    files.sort();
    files.dedup();
    Ok(Compiled { spirv: artifact.as_binary().to_vec(), files })
}
