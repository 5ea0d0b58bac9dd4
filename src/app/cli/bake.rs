//! `yamidama bake`: the game's content made by code, written under assets/ (or compared).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

// `yamidama bake`'s options: each field's doc comment is its line in --help.
#[derive(Args, Clone)]
pub struct BakeOpts {
    /// Where to write (the files land in DIR/models and DIR/scenes).
    #[arg(long, default_value = "assets")]
    pub out: PathBuf,
    /// Write nothing; compare with what is in DIR and fail if any file differs.
    #[arg(long)]
    pub check: bool,
}

/// `yamidama bake`: makes the content and writes it, or with `--check` compares it.
pub fn run(opts: &BakeOpts) -> Result<()> {
    let t0 = std::time::Instant::now();
    // The fortress's textures come first and take the longest (about a second in a release build).
    eprintln!("bake: making the game's content from src/content: the fortress, the figures, props, the level, sounds");
    let files = crate::content::bake_all(|p| {
        println!("  made {} ({:.1} s)", p.display(), t0.elapsed().as_secs_f64());
    });
    if opts.check {
        let mut differ = Vec::new();
        for f in &files {
            let path = opts.out.join(&f.path);
            if std::fs::read(&path).ok().as_deref() != Some(&f.bytes[..]) {
                differ.push(path.display().to_string());
            }
        }
        if !differ.is_empty() {
            anyhow::bail!("{} baked file(s) differ from what the code makes: {}", differ.len(), differ.join(", "));
        }
        println!("all {} baked files under {} match", files.len(), opts.out.display());
        return Ok(());
    }
    crate::content::write_all(&opts.out, &files)
        .map_err(|e| anyhow::anyhow!("cannot write under {}: {e}", opts.out.display()))?;
    for f in &files {
        println!("wrote {} ({} KiB)", opts.out.join(&f.path).display(), f.bytes.len().div_ceil(1024));
    }
    Ok(())
}
