//! The node hierarchy: each node's world matrix (TRS or matrix, composed down from the roots of
//! the scene shown), and the list of mesh instances it places, in traversal order, so the first
//! instance of a mesh is well defined. Cycles and nodes with two parents are refused.

use super::schema::{Node, Root};
use super::{err, FORMAT_GLTF};
use crate::error::Result;

/// A column-major 4×4 matrix, as glTF stores it.
pub(crate) type Mat4 = [f64; 16];

pub(crate) const IDENTITY: Mat4 = [1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1.];

pub(crate) fn mul(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut m = [0.0; 16];
    for c in 0..4 {
        for r in 0..4 {
            m[c * 4 + r] = (0..4).map(|k| a[k * 4 + r] * b[c * 4 + k]).sum();
        }
    }
    m
}

/// `m` applied to a point.
#[inline]
pub(crate) fn apply(m: &Mat4, p: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|r| m[r] * p[0] + m[4 + r] * p[1] + m[8 + r] * p[2] + m[12 + r])
}

/// The inverse of `m`'s upper-left 3×3 (row-major result), or `None` when it is (nearly) singular.
pub(crate) fn inverse_linear(m: &Mat4) -> Option<[[f64; 3]; 3]> {
    let a = |r: usize, c: usize| m[c * 4 + r];
    let cof = [
        [
            a(1, 1) * a(2, 2) - a(1, 2) * a(2, 1),
            a(0, 2) * a(2, 1) - a(0, 1) * a(2, 2),
            a(0, 1) * a(1, 2) - a(0, 2) * a(1, 1),
        ],
        [
            a(1, 2) * a(2, 0) - a(1, 0) * a(2, 2),
            a(0, 0) * a(2, 2) - a(0, 2) * a(2, 0),
            a(0, 2) * a(1, 0) - a(0, 0) * a(1, 2),
        ],
        [
            a(1, 0) * a(2, 1) - a(1, 1) * a(2, 0),
            a(0, 1) * a(2, 0) - a(0, 0) * a(2, 1),
            a(0, 0) * a(1, 1) - a(0, 1) * a(1, 0),
        ],
    ];
    let det = a(0, 0) * cof[0][0] + a(0, 1) * cof[1][0] + a(0, 2) * cof[2][0];
    let scale = (0..3).flat_map(|r| (0..3).map(move |c| (r, c))).map(|(r, c)| a(r, c).abs()).fold(0.0, f64::max);
    if !det.is_finite() || scale == 0.0 || det.abs() <= 1e-12 * scale.powi(3) {
        return None;
    }
    Some(cof.map(|row| row.map(|v| v / det)))
}

fn local_matrix(i: usize, n: &Node) -> Result<Mat4> {
    let bad = |what: &str| err(FORMAT_GLTF, format!("node {i}: {what}"));
    let m = if let Some(m) = &n.matrix {
        let m: Mat4 = m.as_slice().try_into().map_err(|_| bad("matrix must have 16 numbers"))?;
        m
    } else {
        let t = n.translation.as_deref().unwrap_or(&[0.0, 0.0, 0.0]);
        let q = n.rotation.as_deref().unwrap_or(&[0.0, 0.0, 0.0, 1.0]);
        let s = n.scale.as_deref().unwrap_or(&[1.0, 1.0, 1.0]);
        if t.len() != 3 || q.len() != 4 || s.len() != 3 {
            return Err(bad("translation, rotation or scale has the wrong number of values"));
        }
        let (x, y, z, w) = (q[0], q[1], q[2], q[3]);
        let r = [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
            [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
            [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)],
        ];
        let mut m = IDENTITY;
        for c in 0..3 {
            for row in 0..3 {
                m[c * 4 + row] = r[row][c] * s[c];
            }
        }
        m[12..15].copy_from_slice(t);
        m
    };
    if !m.iter().all(|v| v.is_finite()) {
        return Err(bad("its transform has a NaN or infinite value"));
    }
    Ok(m)
}

/// Every (mesh, world matrix) the scene shows, depth first, children in file order.
pub(crate) fn mesh_instances(root: &Root) -> Result<Vec<(usize, Mat4)>> {
    let nodes = &root.nodes;
    let roots: Vec<u64> = match (root.scene, root.scenes.is_empty()) {
        (Some(s), _) => root
            .scenes
            .get(s as usize)
            .ok_or_else(|| err(FORMAT_GLTF, format!("the default scene {s} does not exist")))?
            .nodes
            .clone(),
        // No default scene: every node that is nobody's child.
        _ => {
            let mut is_child = vec![false; nodes.len()];
            for n in nodes {
                for &c in &n.children {
                    if let Some(f) = is_child.get_mut(c as usize) {
                        *f = true;
                    }
                }
            }
            (0..nodes.len() as u64).filter(|&i| !is_child[i as usize]).collect()
        }
    };
    let mut seen = vec![false; nodes.len()];
    let mut out = Vec::new();
    let mut stack: Vec<(u64, Mat4)> = roots.iter().rev().map(|&r| (r, IDENTITY)).collect();
    while let Some((i, parent)) = stack.pop() {
        let node = nodes.get(i as usize).ok_or_else(|| err(FORMAT_GLTF, format!("node {i} does not exist")))?;
        if std::mem::replace(&mut seen[i as usize], true) {
            return Err(err(
                FORMAT_GLTF,
                format!("node {i} is reached twice (two parents, or a cycle in the node hierarchy)"),
            ));
        }
        let world = mul(&parent, &local_matrix(i as usize, node)?);
        if let Some(m) = node.mesh {
            if m as usize >= root.meshes.len() {
                return Err(err(FORMAT_GLTF, format!("node {i} refers to mesh {m}, which does not exist")));
            }
            out.push((m as usize, world));
        }
        for &c in node.children.iter().rev() {
            stack.push((c, world));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trs_composes_and_inverts() {
        let n: Node = serde_json::from_str(
            r#"{"translation":[1,2,3],"rotation":[0,0,0.7071067811865476,0.7071067811865476],"scale":[2,2,2]}"#,
        )
        .unwrap();
        let m = local_matrix(0, &n).unwrap();
        let p = apply(&m, [1.0, 0.0, 0.0]);
        assert!((p[0] - 1.0).abs() < 1e-12 && (p[1] - 4.0).abs() < 1e-12 && (p[2] - 3.0).abs() < 1e-12, "{p:?}");
        let inv = inverse_linear(&m).unwrap();
        let d = [0.0, 2.0, 0.0]; // world +y is local +x (rotated 90° about z, scaled 2)
        let l: Vec<f64> = (0..3).map(|r| (0..3).map(|c| inv[r][c] * d[c]).sum()).collect();
        assert!((l[0] - 1.0).abs() < 1e-12 && l[1].abs() < 1e-12, "{l:?}");
        let zero: Node = serde_json::from_str(r#"{"scale":[0,1,1]}"#).unwrap();
        assert!(inverse_linear(&local_matrix(0, &zero).unwrap()).is_none());
    }

    #[test]
    fn cycles_and_bad_references_are_errors() {
        let r: Root =
            serde_json::from_str(r#"{"nodes":[{"children":[1]},{"children":[0]}],"scenes":[{"nodes":[0]}],"scene":0}"#)
                .unwrap();
        assert!(mesh_instances(&r).unwrap_err().to_string().contains("reached twice"));
        let r: Root = serde_json::from_str(r#"{"nodes":[{"children":[7]}]}"#).unwrap();
        assert!(mesh_instances(&r).unwrap_err().to_string().contains("node 7 does not exist"));
        let r: Root = serde_json::from_str(r#"{"nodes":[{"matrix":[1,0,0]}]}"#).unwrap();
        assert!(mesh_instances(&r).unwrap_err().to_string().contains("16 numbers"));
    }
}
