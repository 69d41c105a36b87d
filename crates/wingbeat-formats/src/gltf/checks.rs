//! Checks before and around the `gltf` crate: what its validation indexes
//! without checking, buffers, and accessor bounds.

use std::path::Path;

use base64::Engine as _;

use super::bad;
use crate::error::FormatError;

/// The JSON document of glTF or GLB bytes, when it can be found and parsed.
fn json_of(bytes: &[u8]) -> Option<serde_json::Value> {
    let text = if bytes.starts_with(b"glTF") {
        let len = u32::from_le_bytes(bytes.get(12..16)?.try_into().ok()?) as usize;
        bytes.get(20..20usize.checked_add(len)?)?
    } else {
        bytes
    };
    serde_json::from_slice(text).ok()
}

/// Checks what the gltf crate's validation indexes without checking: each
/// primitive's attribute and morph-target accessors must exist.
pub(super) fn precheck(bytes: &[u8], path: &Path) -> Result<(), FormatError> {
    let Some(doc) = json_of(bytes) else {
        return Ok(()); // the parser gives the error
    };
    fn list(v: &serde_json::Value) -> Vec<&serde_json::Value> {
        v.as_array().map_or(Vec::new(), |a| a.iter().collect())
    }
    let one_of = |v: &serde_json::Value, allowed: &[&str], what: String| {
        if v.is_null() || v.as_str().is_some_and(|s| allowed.contains(&s)) {
            Ok(())
        } else {
            Err(bad(
                path,
                format!("{what} is {v}; it must be one of {}", allowed.join(", ")),
            ))
        }
    };
    for (ai, a) in list(&doc["animations"]).into_iter().enumerate() {
        for (si, smp) in list(&a["samplers"]).into_iter().enumerate() {
            one_of(
                &smp["interpolation"],
                &["LINEAR", "STEP", "CUBICSPLINE"],
                format!("animation {ai}, sampler {si}: interpolation"),
            )?;
        }
        for (ci, ch) in list(&a["channels"]).into_iter().enumerate() {
            one_of(
                &ch["target"]["path"],
                &["translation", "rotation", "scale", "weights"],
                format!("animation {ai}, channel {ci}: target path"),
            )?;
        }
    }
    for (i, a) in list(&doc["accessors"]).into_iter().enumerate() {
        one_of(
            &a["type"],
            &["SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"],
            format!("accessor {i}: type"),
        )?;
        if !a["componentType"]
            .as_u64()
            .is_some_and(|c| [5120, 5121, 5122, 5123, 5125, 5126].contains(&c))
        {
            return Err(bad(
                path,
                format!(
                    "accessor {i}: componentType {} is not a glTF component type",
                    a["componentType"]
                ),
            ));
        }
    }
    let accessors = list(&doc["accessors"]).len();
    for (mi, m) in list(&doc["meshes"]).into_iter().enumerate() {
        for (pi, p) in list(&m["primitives"]).into_iter().enumerate() {
            let mut maps = vec![&p["attributes"]];
            if let Some(t) = p["targets"].as_array() {
                maps.extend(t.iter());
            }
            for map in maps {
                let Some(obj) = map.as_object() else { continue };
                for (name, v) in obj {
                    if v.as_u64().is_none_or(|i| i as usize >= accessors) {
                        return Err(bad(
                            path,
                            format!("mesh {mi}, primitive {pi}: attribute {name} names accessor {v}, but the file has {accessors}"),
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}

/// The buffers' bytes: the GLB's binary chunk, data URIs, or files beside
/// the glTF.
pub(super) fn load_buffers(g: &mut gltf::Gltf, path: &Path) -> Result<Vec<Vec<u8>>, FormatError> {
    let mut out = Vec::new();
    // The binary chunk is taken from the document, not copied (a wing's
    // animation can be hundreds of megabytes).
    let mut blob = g.blob.take();
    for b in g.document.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| {
                bad(
                    path,
                    format!(
                        "buffer {} refers to a binary chunk the file does not have",
                        b.index()
                    ),
                )
            })?,
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (_, b64) = rest.split_once(";base64,").ok_or_else(|| {
                        bad(
                            path,
                            format!("buffer {}: only base64 data URIs are read", b.index()),
                        )
                    })?;
                    base64::engine::general_purpose::STANDARD
                        .decode(b64)
                        .map_err(|e| bad(path, format!("buffer {}: bad base64: {e}", b.index())))?
                } else {
                    let file = path.parent().unwrap_or(Path::new(".")).join(uri);
                    crate::input_file::read(&file, crate::input_file::Kind::Gltf)?
                }
            }
        };
        if data.len() < b.length() {
            return Err(bad(
                path,
                format!(
                    "buffer {} has {} bytes, but the file declares {}",
                    b.index(),
                    data.len(),
                    b.length()
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// Every accessor must lie inside its buffer view and every view inside its
/// buffer, so that reading can never run past the data.
pub(super) fn check_accessors(
    doc: &gltf::Document,
    buffers: &[Vec<u8>],
    path: &Path,
) -> Result<(), FormatError> {
    for v in doc.views() {
        let end = v.offset().checked_add(v.length());
        if end.is_none_or(|e| e > buffers[v.buffer().index()].len()) {
            return Err(bad(
                path,
                format!(
                    "buffer view {} runs past the end of buffer {}",
                    v.index(),
                    v.buffer().index()
                ),
            ));
        }
    }
    // `count` items of `size` bytes from `offset` in `view` every `stride`.
    let fits = |view: &gltf::buffer::View, offset: usize, count: usize, size: usize| {
        let stride = view.stride().unwrap_or(size);
        (count - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(size))
            .and_then(|x| x.checked_add(offset))
            .is_some_and(|n| n <= view.length())
    };
    for a in doc.accessors() {
        let at = |m: String| bad(path, format!("accessor {} {m}", a.index()));
        if a.count() == 0 {
            return Err(at("has no elements".into()));
        }
        match a.view() {
            Some(view) => {
                if !fits(&view, a.offset(), a.count(), a.size()) {
                    return Err(at(format!(
                        "runs past the end of buffer view {}",
                        view.index()
                    )));
                }
            }
            // Only a sparse accessor may leave out its view (its base is zeros).
            None if a.sparse().is_some() => {}
            None => return Err(at("has no buffer view".into())),
        }
        if let Some(sp) = a.sparse() {
            let n = sp.count();
            if n == 0 || n > a.count() {
                return Err(at(format!(
                    "has {n} sparse values for {} elements",
                    a.count()
                )));
            }
            let (iv, vv) = (sp.indices().view(), sp.values().view());
            let index_size = sp.indices().index_type().size();
            if !fits(&iv, sp.indices().offset(), n, index_size) {
                return Err(at(format!(
                    "its sparse indices run past the end of buffer view {}",
                    iv.index()
                )));
            }
            if !fits(&vv, sp.values().offset(), n, a.size()) {
                return Err(at(format!(
                    "its sparse values run past the end of buffer view {}",
                    vv.index()
                )));
            }
            // The reader merges the values in index order, so the indices
            // must increase and stay below the element count.
            let data = &buffers[iv.buffer().index()];
            let stride = iv.stride().unwrap_or(index_size);
            let start = iv.offset() + sp.indices().offset();
            let mut last: Option<u64> = None;
            for k in 0..n {
                let o = start + k * stride;
                let b = &data[o..o + index_size];
                let i = match index_size {
                    1 => u64::from(b[0]),
                    2 => u64::from(u16::from_le_bytes([b[0], b[1]])),
                    _ => u64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
                };
                if i >= a.count() as u64 || last.is_some_and(|l| i <= l) {
                    return Err(at(format!(
                        "has sparse index {k} = {i}; the indices must increase and stay below {}",
                        a.count()
                    )));
                }
                last = Some(i);
            }
        }
    }
    Ok(())
}
