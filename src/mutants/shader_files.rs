//! The shaders a mutant edits: the base set (DIR's or the built-in), a mutant applied
//! to it, as a `ShaderSet` for naga or as a folder for a child `ptkit check`.

use super::catalogue::candidates;
use super::error::MutantsError;
use super::mutant::Mutant;
use crate::gpu::shaders::{built_in_file, ShaderSet, FILES};
use std::path::Path;

/// The six WGSL files the mutants start from: DIR's (`--shaders DIR`) where it has them, else
/// the built-in ones.
pub fn base_shaders(shaders: Option<&Path>) -> Result<Vec<(&'static str, String)>, MutantsError> {
    Ok(match shaders {
        Some(dir) => {
            ShaderSet::from_dir(dir)?;
            FILES
                .iter()
                .map(|f| {
                    let p = dir.join(f);
                    Ok((
                        *f,
                        if p.exists() {
                            std::fs::read_to_string(&p)?
                        } else {
                            built_in_file(f).expect("known").to_string()
                        },
                    ))
                })
                .collect::<Result<Vec<_>, MutantsError>>()?
        }
        None => FILES
            .iter()
            .map(|f| (*f, built_in_file(f).expect("known").to_string()))
            .collect(),
    })
}

/// The catalogue of the wanted files, split by naga into valid and invalid mutants.
pub fn catalogue(
    base: &[(&'static str, String)],
    wanted: &dyn Fn(&str) -> bool,
) -> (Vec<Mutant>, Vec<Mutant>) {
    let mut valid = Vec::new();
    let mut invalid = Vec::new();
    for (file, src) in base {
        if !wanted(file) {
            continue;
        }
        for m in candidates(file, src) {
            let set = shader_set(base, &m);
            if set.validate().is_ok() {
                valid.push(m);
            } else {
                invalid.push(m);
            }
        }
    }
    (valid, invalid)
}

/// The unmutated text of shader `file`.
pub fn source<'b>(base: &'b [(&'static str, String)], file: &str) -> &'b str {
    &base
        .iter()
        .find(|(f, _)| *f == file)
        .expect("a base shader")
        .1
}

/// The shader set with mutant `m` applied to its file.
pub fn shader_set(base: &[(&'static str, String)], m: &Mutant) -> ShaderSet {
    let mut files: Vec<(&str, String)> = base.iter().map(|(f, s)| (*f, s.clone())).collect();
    for (f, s) in files.iter_mut() {
        if *f == m.file {
            *s = m.apply(s);
        }
    }
    let get = |name: &str| {
        files
            .iter()
            .find(|(f, _)| *f == name)
            .expect("file")
            .1
            .clone()
    };
    ShaderSet {
        pass1: format!("{}\n{}", get("common.wgsl"), get("pass1_classify.wgsl")),
        pass2: format!("{}\n{}", get("common.wgsl"), get("pass2_raster.wgsl")),
        compact: get("pass2_compact.wgsl"),
        centroid_keys: get("centroid_keys.wgsl"),
        radix_sort: get("radix_sort.wgsl"),
    }
}

pub(super) fn write_dir(
    dir: &Path,
    base: &[(&'static str, String)],
    m: &Mutant,
) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    for (f, s) in base {
        let text = if *f == m.file { m.apply(s) } else { s.clone() };
        std::fs::write(dir.join(f), text)?;
    }
    Ok(())
}
