//! Import of Gmsh meshes, format version 4.1 ASCII (what Gmsh 4.1 and later write by
//! default): nodes, 3-node triangles, 4-node quadrangles and 8-node hexahedra, with
//! physical groups as parts (Gmsh reference manual, Sec. 10.1 "MSH file format").
//! Version 4.0 orders its entity and block headers differently and is refused, as are
//! 2.x and binary files: re-export with `gmsh -format msh41`.
//!
//! Elements of an entity with no physical group get part 0. Node tags may be sparse;
//! they are renumbered 0.. in file order. Other element types (points, lines,
//! second-order elements) are skipped and counted.

use std::collections::HashMap;

use ditch_math::DVec3;

use crate::error::FeError;
use crate::model::ModelBuilder;

/// A mesh read from a `.msh` file.
#[derive(Clone, Debug, Default)]
pub struct GmshMesh {
    /// Node positions (renumbered 0..).
    pub nodes: Vec<DVec3>,
    /// Gmsh tag of each node.
    pub node_tags: Vec<usize>,
    /// Quads (node ids) with their physical group tag.
    pub quads: Vec<([usize; 4], i32)>,
    /// Triangles with their physical group tag.
    pub triangles: Vec<([usize; 3], i32)>,
    /// Hexahedra with their physical group tag.
    pub hexes: Vec<([usize; 8], i32)>,
    /// Physical names: (dimension, tag, name).
    pub physical_names: Vec<(i32, i32, String)>,
    /// Elements of other types, skipped.
    pub skipped: usize,
}

fn err(line: usize, what: &str) -> FeError {
    FeError::Mesh(format!("gmsh line {line}: {what}"))
}

struct Lines<'a> {
    it: std::iter::Enumerate<std::str::Lines<'a>>,
    line: usize,
}

impl<'a> Lines<'a> {
    fn next(&mut self) -> Result<&'a str, FeError> {
        for (i, l) in self.it.by_ref() {
            self.line = i + 1;
            let t = l.trim();
            if !t.is_empty() {
                return Ok(t);
            }
        }
        Err(err(self.line, "unexpected end of file"))
    }
    fn nums<T: std::str::FromStr>(&mut self) -> Result<Vec<T>, FeError> {
        let l = self.next()?;
        l.split_whitespace().map(|w| w.parse::<T>().map_err(|_| err(self.line, &format!("bad number `{w}`")))).collect()
    }
}

impl GmshMesh {
    /// Parse the text of a version-4.1 ASCII `.msh` file.
    pub fn parse(text: &str) -> Result<Self, FeError> {
        let mut m = GmshMesh::default();
        let mut l = Lines { it: text.lines().enumerate(), line: 0 };
        // entity (dim, tag) -> first physical tag
        let mut phys: HashMap<(i32, i32), i32> = HashMap::new();
        let mut tag_to_id: HashMap<usize, usize> = HashMap::new();
        let mut seen_format = false;
        while let Ok(head) = l.next() {
            match head {
                "$MeshFormat" => {
                    let f = l.next()?;
                    let mut w = f.split_whitespace();
                    let ver: f64 =
                        w.next().and_then(|v| v.parse().ok()).ok_or_else(|| err(l.line, "bad $MeshFormat"))?;
                    let ftype: i32 = w.next().and_then(|v| v.parse().ok()).unwrap_or(-1);
                    if ver != 4.1 {
                        let why = format!("version {ver}: only MSH 4.1 is read (gmsh -format msh41)");
                        return Err(err(l.line, &why));
                    }
                    if ftype != 0 {
                        return Err(err(l.line, "binary .msh: only ASCII is read"));
                    }
                    seen_format = true;
                    expect(&mut l, "$EndMeshFormat")?;
                }
                "$PhysicalNames" => {
                    let n: usize = l.nums::<usize>()?[0];
                    for _ in 0..n {
                        let s = l.next()?;
                        let mut w = s.splitn(3, char::is_whitespace);
                        let d: i32 =
                            w.next().and_then(|v| v.parse().ok()).ok_or_else(|| err(l.line, "bad physical name"))?;
                        let t: i32 = w
                            .next()
                            .and_then(|v| v.trim().parse().ok())
                            .ok_or_else(|| err(l.line, "bad physical name"))?;
                        let name = w.next().unwrap_or("").trim().trim_matches('"').to_string();
                        m.physical_names.push((d, t, name));
                    }
                    expect(&mut l, "$EndPhysicalNames")?;
                }
                "$Entities" => {
                    let c = l.nums::<usize>()?;
                    if c.len() < 4 {
                        return Err(err(l.line, "bad $Entities counts"));
                    }
                    for (dim, &count) in c.iter().take(4).enumerate() {
                        for _ in 0..count {
                            let v = l.nums::<f64>()?;
                            // point: tag x y z nphys tags; others: tag 6 box values nphys tags ...
                            let k = if dim == 0 { 4 } else { 7 };
                            if v.len() <= k {
                                return Err(err(l.line, "short entity line"));
                            }
                            let np = v[k] as usize;
                            if np > 0 && v.len() > k + 1 {
                                phys.insert((dim as i32, v[0] as i32), v[k + 1] as i32);
                            }
                        }
                    }
                    expect(&mut l, "$EndEntities")?;
                }
                "$Nodes" => {
                    let h = l.nums::<usize>()?;
                    let blocks = h[0];
                    for _ in 0..blocks {
                        let b = l.nums::<i64>()?;
                        if b.len() < 4 {
                            return Err(err(l.line, "bad node block header"));
                        }
                        let (param, n) = (b[2] != 0, b[3] as usize);
                        let mut tags = Vec::with_capacity(n);
                        for _ in 0..n {
                            tags.push(l.nums::<usize>()?[0]);
                        }
                        for t in tags {
                            let x = l.nums::<f64>()?;
                            if x.len() < 3 || (param && x.len() < 4) {
                                return Err(err(l.line, "bad node coordinates"));
                            }
                            tag_to_id.insert(t, m.nodes.len());
                            m.node_tags.push(t);
                            m.nodes.push(DVec3::new(x[0], x[1], x[2]));
                        }
                    }
                    expect(&mut l, "$EndNodes")?;
                }
                "$Elements" => {
                    let h = l.nums::<usize>()?;
                    for _ in 0..h[0] {
                        let b = l.nums::<i64>()?;
                        if b.len() < 4 {
                            return Err(err(l.line, "bad element block header"));
                        }
                        let (dim, ent, ty, n) = (b[0] as i32, b[1] as i32, b[2], b[3] as usize);
                        let part = phys.get(&(dim, ent)).copied().unwrap_or(0);
                        for _ in 0..n {
                            let v = l.nums::<usize>()?;
                            let line = l.line;
                            let ids = |k: usize| -> Result<Vec<usize>, FeError> {
                                if v.len() < k + 1 {
                                    return Err(err(line, "element with too few nodes"));
                                }
                                v[1..=k]
                                    .iter()
                                    .map(|t| {
                                        tag_to_id.get(t).copied().ok_or_else(|| {
                                            err(line, &format!("element {}: unknown node tag {t}", v[0]))
                                        })
                                    })
                                    .collect()
                            };
                            match ty {
                                2 => {
                                    let i = ids(3)?;
                                    m.triangles.push(([i[0], i[1], i[2]], part));
                                }
                                3 => {
                                    let i = ids(4)?;
                                    m.quads.push(([i[0], i[1], i[2], i[3]], part));
                                }
                                5 => {
                                    let i = ids(8)?;
                                    m.hexes.push((std::array::from_fn(|k| i[k]), part));
                                }
                                _ => m.skipped += 1,
                            }
                        }
                    }
                    expect(&mut l, "$EndElements")?;
                }
                s if s.starts_with('$') => {
                    // skip an unknown section
                    let end = format!("$End{}", &s[1..]);
                    loop {
                        if l.next()? == end {
                            break;
                        }
                    }
                }
                other => return Err(err(l.line, &format!("unexpected `{other}`"))),
            }
        }
        if !seen_format {
            return Err(err(0, "no $MeshFormat section"));
        }
        Ok(m)
    }

    /// Read a `.msh` file.
    pub fn read(path: &std::path::Path) -> Result<Self, FeError> {
        let text = std::fs::read_to_string(path).map_err(|e| FeError::Mesh(format!("{}: {e}", path.display())))?;
        Self::parse(&text)
    }

    /// Tag of a physical group by name.
    pub fn physical(&self, name: &str) -> Option<i32> {
        self.physical_names.iter().find(|p| p.2 == name).map(|p| p.1)
    }

    /// Add nodes, quads (as shells) and hexes to a builder: `shell_section(part)` and
    /// `solid_section(part)` give the section of each physical group (`None`: skip
    /// those elements). Triangles are added as 3-node shells. Returns the node offset.
    pub fn add_to(
        &self,
        b: &mut ModelBuilder,
        shell_section: impl Fn(i32) -> Option<usize>,
        solid_section: impl Fn(i32) -> Option<usize>,
    ) -> usize {
        let off = b.n_nodes();
        for &p in &self.nodes {
            b.add_node(p);
        }
        for (q, part) in &self.quads {
            if let Some(s) = shell_section(*part) {
                b.add_shell(q.map(|n| n + off), s);
            }
        }
        for (t, part) in &self.triangles {
            if let Some(s) = shell_section(*part) {
                b.add_triangle(t.map(|n| n + off), s);
            }
        }
        for (h, part) in &self.hexes {
            if let Some(s) = solid_section(*part) {
                b.add_hex(h.map(|n| n + off), s);
            }
        }
        off
    }
}

fn expect(l: &mut Lines<'_>, end: &str) -> Result<(), FeError> {
    let s = l.next()?;
    if s == end { Ok(()) } else { Err(err(l.line, &format!("expected {end}, found `{s}`"))) }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) const SQUARE: &str = r#"$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
1
2 7 "panel"
$EndPhysicalNames
$Entities
0 0 1 0
1 0 0 0 1 1 0 1 7 0
$EndEntities
$Nodes
1 9 1 9
2 1 0 9
1
2
3
4
5
6
7
8
9
0 0 0
0.5 0 0
1 0 0
0 0.5 0
0.5 0.5 0
1 0.5 0
0 1 0
0.5 1 0
1 1 0
$EndNodes
$Elements
1 4 1 4
2 1 3 4
1 1 2 5 4
2 2 3 6 5
3 4 5 8 7
4 5 6 9 8
$EndElements
"#;

    #[test]
    fn reads_quads_with_physical_groups() {
        let m = GmshMesh::parse(SQUARE).unwrap();
        assert_eq!(m.nodes.len(), 9);
        assert_eq!(m.quads.len(), 4);
        assert_eq!(m.physical("panel"), Some(7));
        assert!(m.quads.iter().all(|q| q.1 == 7));
        let mut b = ModelBuilder::new();
        let s = b.add_shell_section(crate::ShellSection {
            thickness: 0.002,
            integration_points: 3,
            material: "steel".into(),
            hourglass: Default::default(),
        });
        m.add_to(&mut b, |p| (p == 7).then_some(s), |_| None);
        let model = b.build().unwrap();
        assert_eq!(model.n_shells(), 4);
        assert!((model.total_mass() - 7850.0 * 0.002).abs() < 1e-9);
    }

    #[test]
    fn rejects_old_format_and_bad_tags() {
        let old = SQUARE.replace("4.1 0 8", "2.2 0 8");
        assert!(GmshMesh::parse(&old).unwrap_err().to_string().contains("only MSH 4.1"));
        // 4.0 swaps the block headers' tag and dimension: refused, not misread
        let v40 = SQUARE.replace("4.1 0 8", "4 0 8");
        assert!(GmshMesh::parse(&v40).unwrap_err().to_string().contains("version 4: only MSH 4.1"));
        let bad = SQUARE.replace("4 5 6 9 8", "4 5 6 99 8");
        assert!(GmshMesh::parse(&bad).unwrap_err().to_string().contains("unknown node tag 99"));
    }
}
