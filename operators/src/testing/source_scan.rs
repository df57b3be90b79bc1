//! [`implementors_in_sources`]: the types a crate's sources implement a trait for, read as text,
//! and [`check_catalogue_coverage`], which compares them with a catalogue's kinds, so a
//! catalogue's coverage test fails when a new type has no entry (the operators' catalogue and the
//! priors' use it alike).

use std::collections::BTreeSet;
use std::path::Path;

/// The names `X` of every `impl<..> Trait<..> for X` (or `impl Trait<..> for X`) in the `.rs`
/// files below `dir`, whitespace folded, skipping the impl's own generics (so a bound such as
/// `impl<P: Trait<T>> Other for Y` does not count `Y`) and the files whose path ends with one of
/// `skip` (a test stand-in, say). Macro-generated impls over `$ptr` are not names and drop out.
///
/// # Errors
/// A directory or file that cannot be read.
pub fn implementors_in_sources(
    dir: &Path,
    trait_name: &str,
    skip: &[&str],
) -> std::io::Result<BTreeSet<String>> {
    let mut found = BTreeSet::new();
    walk(dir, &format!("{trait_name}<"), skip, &mut found)?;
    Ok(found)
}

/// `Ok` when the catalogue whose entries have `kinds` covers every type below `src_dir` that
/// implements `trait_name` (see [`implementors_in_sources`], with `skip`), and lists no kind that
/// is no such type. `known` are types the scan must find, so that a broken scan cannot pass
/// vacuously; `catalogue_file` is named in the message of a missing entry.
///
/// # Errors
/// The sources cannot be read, the scan missed a `known` type, a type has no entry, or a kind is
/// stale; the message names them.
pub fn check_catalogue_coverage<'a>(
    src_dir: &Path,
    trait_name: &str,
    skip: &[&str],
    known: &[&str],
    kinds: impl IntoIterator<Item = &'a str>,
    catalogue_file: &str,
) -> Result<(), String> {
    let types = implementors_in_sources(src_dir, trait_name, skip)
        .map_err(|e| format!("reading the sources below {}: {e}", src_dir.display()))?;
    let kinds: BTreeSet<&str> = kinds.into_iter().collect();
    if let Some(missed) = known.iter().find(|k| !types.contains(**k)) {
        return Err(format!("the source scan missed {missed}: {types:?}"));
    }
    let missing: Vec<&String> = types
        .iter()
        .filter(|t| !kinds.contains(t.as_str()))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "types implementing {trait_name} without a catalogue entry (add one line to \
             {catalogue_file}): {missing:?}"
        ));
    }
    let stale: Vec<&&str> = kinds.iter().filter(|k| !types.contains(**k)).collect();
    if !stale.is_empty() {
        return Err(format!(
            "catalogue kinds that are no type implementing {trait_name}: {stale:?}"
        ));
    }
    Ok(())
}

fn walk(
    dir: &Path,
    prefix: &str,
    skip: &[&str],
    found: &mut BTreeSet<String>,
) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            walk(&path, prefix, skip, found)?;
        } else if path.extension().is_some_and(|e| e == "rs")
            && !skip.iter().any(|s| path.ends_with(s))
        {
            let text = std::fs::read_to_string(&path)?;
            for chunk in text.split("impl").skip(1) {
                if let Some(ty) = implemented_for(chunk, prefix) {
                    found.insert(ty);
                }
            }
        }
    }
    Ok(())
}

/// The type after ` for ` when the impl header in `chunk` (text after an `impl`, up to its
/// brace) names a trait starting with `prefix` right after its generics.
fn implemented_for(chunk: &str, prefix: &str) -> Option<String> {
    let header: String = chunk
        .split('{')
        .next()
        .unwrap_or("")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    let mut depth = 0usize;
    let start = header
        .char_indices()
        .find(|&(_, c)| {
            match c {
                '<' => depth += 1,
                '>' => depth = depth.saturating_sub(1),
                _ => return depth == 0 && !c.is_whitespace(),
            }
            false
        })
        .map_or(header.len(), |(i, _)| i);
    let rest = header[start..].strip_prefix(prefix)?;
    let for_at = rest.find(" for ")?;
    let ty: String = rest[for_at + 5..]
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect();
    (!ty.is_empty()).then_some(ty)
}

#[cfg(test)]
mod tests {
    use super::implemented_for;

    #[test]
    fn headers_name_the_implementing_type_only_for_the_trait_itself() {
        let p = "LinearOperator<";
        assert_eq!(
            implemented_for("<T: Scalar> LinearOperator<T> for Stack<T> {", p).as_deref(),
            Some("Stack")
        );
        assert_eq!(
            implemented_for(" LinearOperator<f64>\n  for Dense {", p).as_deref(),
            Some("Dense")
        );
        // A bound in the generics is not the trait implemented.
        assert_eq!(
            implemented_for("<L: LinearOperator<T>> Debug for Wrapper<L> {", p),
            None
        );
        assert_eq!(implemented_for("<T> LinearOperator<T> for $ptr {", p), None);
    }
}
