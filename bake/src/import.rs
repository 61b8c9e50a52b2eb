//! Tetrahedral meshes from files: TetGen `.node`/`.ele` and gmsh `.msh` (format 4.1, ASCII),
//! checked, with errors that name the file, the line and the problem; and reverse
//! Cuthill-McKee reordering for locality.

use springmesh::tetrahedron::{quality, MIN_QUALITY};
use springmesh::Vec3;
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::path::{Path, PathBuf};

/// A mesh read from files: node positions (m), tetrahedra positively oriented.
#[derive(Clone, Debug, PartialEq)]
pub struct Imported {
    /// Node positions (m), in file order unless reordered.
    pub nodes: Vec<[f32; 3]>,
    /// Tetrahedra as indices into `nodes`.
    pub tetrahedra: Vec<[u16; 4]>,
    /// Tetrahedra given in negative orientation and turned over (two nodes swapped).
    pub reoriented: Vec<usize>,
}

/// Capacities the mesh must fit (the firmware's model).
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Most nodes (at most 65536: indices are u16).
    pub nodes: usize,
    /// Most tetrahedra.
    pub tetrahedra: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            nodes: 65_536,
            tetrahedra: usize::MAX,
        }
    }
}

/// What is wrong at a line of a mesh file.
#[derive(Clone, Debug, PartialEq)]
pub enum Problem {
    /// Not what the format allows there.
    Syntax(String),
    /// A tetrahedron names a node the node file does not define.
    MissingNode(i64),
    /// A node index below the file's first index.
    IndexOutOfRange(i64),
    /// The same node index defined twice (first defined at the given line).
    DuplicateNode(i64, usize),
    /// The same four nodes as the tetrahedron at the given line.
    DuplicateTetrahedron(usize),
    /// A tetrahedron with (nearly) no volume against its edges; its quality.
    DegenerateTetrahedron(f32),
    /// A node that no tetrahedron uses (it would have no mass).
    UnusedNode(i64),
    /// More of something than the limits allow: what, how many, the limit.
    TooMany(&'static str, usize, usize),
}

/// A mesh-file error: where and what.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportError {
    /// The file.
    pub file: PathBuf,
    /// The line (1-based), 0 when the problem is the file as a whole.
    pub line: usize,
    /// The problem.
    pub problem: Problem,
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Line 0 is the file as a whole: one that cannot be read, or a gmsh file.
        match self.line {
            0 => write!(f, "{}: ", self.file.display())?,
            line => write!(f, "{}:{line}: ", self.file.display())?,
        }
        match &self.problem {
            Problem::Syntax(s) => write!(f, "{s}"),
            Problem::MissingNode(n) => {
                write!(f, "tetrahedron names node {n}, which is not defined")
            }
            Problem::IndexOutOfRange(n) => write!(f, "node index {n} is out of range"),
            Problem::DuplicateNode(n, l) => {
                write!(f, "node {n} is defined twice (first at line {l})")
            }
            Problem::DuplicateTetrahedron(l) => {
                write!(f, "tetrahedron repeats the one at line {l}")
            }
            Problem::DegenerateTetrahedron(q) => write!(
                f,
                "degenerate tetrahedron (quality {q:.2e}, below {MIN_QUALITY:.0e})"
            ),
            Problem::UnusedNode(n) => write!(f, "node {n} is used by no tetrahedron"),
            Problem::TooMany(what, n, limit) => {
                write!(f, "{n} {what}, more than the {limit} allowed")
            }
        }
    }
}

impl std::error::Error for ImportError {}

/// Lines of a file with their 1-based numbers, comments (`#` to the end) and blank lines
/// dropped.
fn lines(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.lines().enumerate().filter_map(|(k, l)| {
        let l = l.split('#').next().unwrap_or("");
        let f: Vec<&str> = l.split_whitespace().collect();
        (!f.is_empty()).then_some((k + 1, f))
    })
}

fn read(path: &Path) -> Result<String, ImportError> {
    std::fs::read_to_string(path).map_err(|e| ImportError {
        file: path.to_path_buf(),
        line: 0,
        problem: Problem::Syntax(format!("cannot read: {e}")),
    })
}

/// Node tags in file order with their positions and lines, and tetrahedra as tags with lines;
/// checks and compacts them into an [`Imported`].
struct Raw {
    nodes: Vec<(i64, [f64; 3], usize)>,
    tets: Vec<([i64; 4], usize)>,
}

fn assemble(
    raw: Raw,
    node_file: &Path,
    tet_file: &Path,
    limits: Limits,
) -> Result<Imported, ImportError> {
    let err = |file: &Path, line: usize, problem| ImportError {
        file: file.to_path_buf(),
        line,
        problem,
    };
    if raw.nodes.len() > limits.nodes.min(65_536) {
        return Err(err(
            node_file,
            0,
            Problem::TooMany("nodes", raw.nodes.len(), limits.nodes.min(65_536)),
        ));
    }
    if raw.tets.len() > limits.tetrahedra {
        return Err(err(
            tet_file,
            0,
            Problem::TooMany("tetrahedra", raw.tets.len(), limits.tetrahedra),
        ));
    }
    let mut index: HashMap<i64, (u16, usize)> = HashMap::new();
    for (k, (tag, _, line)) in raw.nodes.iter().enumerate() {
        if let Some((_, first)) = index.insert(*tag, (k as u16, *line)) {
            return Err(err(node_file, *line, Problem::DuplicateNode(*tag, first)));
        }
    }
    let nodes: Vec<[f32; 3]> = raw
        .nodes
        .iter()
        .map(|(_, p, _)| p.map(|c| c as f32))
        .collect();
    let mut seen: HashMap<[u16; 4], usize> = HashMap::new();
    let mut used = vec![false; nodes.len()];
    let mut tetrahedra = Vec::with_capacity(raw.tets.len());
    let mut reoriented = Vec::new();
    for (k, (tags, line)) in raw.tets.iter().enumerate() {
        let mut t = [0u16; 4];
        for (slot, tag) in t.iter_mut().zip(tags) {
            *slot = match index.get(tag) {
                Some((i, _)) => *i,
                None => return Err(err(tet_file, *line, Problem::MissingNode(*tag))),
            };
        }
        let x = t.map(|i| {
            let p = nodes[i as usize];
            Vec3::new(p[0], p[1], p[2])
        });
        let q = quality(x);
        if q.abs() < MIN_QUALITY || q.is_nan() {
            return Err(err(
                tet_file,
                *line,
                Problem::DegenerateTetrahedron(q.abs()),
            ));
        }
        if q < 0.0 {
            t.swap(2, 3);
            reoriented.push(k);
        }
        let mut key = t;
        key.sort_unstable();
        if let Some(first) = seen.insert(key, *line) {
            return Err(err(tet_file, *line, Problem::DuplicateTetrahedron(first)));
        }
        for i in t {
            used[i as usize] = true;
        }
        tetrahedra.push(t);
    }
    if let Some(k) = used.iter().position(|u| !u) {
        return Err(err(
            node_file,
            raw.nodes[k].2,
            Problem::UnusedNode(raw.nodes[k].0),
        ));
    }
    Ok(Imported {
        nodes,
        tetrahedra,
        reoriented,
    })
}

fn number<T: std::str::FromStr>(
    file: &Path,
    line: usize,
    field: Option<&&str>,
    what: &str,
) -> Result<T, ImportError> {
    field
        .and_then(|f| f.parse().ok())
        .ok_or_else(|| ImportError {
            file: file.to_path_buf(),
            line,
            problem: Problem::Syntax(format!(
                "expected {what}, found {:?}",
                field.copied().unwrap_or("end of line")
            )),
        })
}

/// Reads TetGen's `.node` and `.ele` files (0- or 1-based; attributes and markers ignored;
/// 4-node tetrahedra, or the first 4 nodes of 10-node ones).
pub fn read_tetgen(
    node_file: &Path,
    ele_file: &Path,
    limits: Limits,
) -> Result<Imported, ImportError> {
    let text = read(node_file)?;
    let mut it = lines(&text);
    let (hl, header) = it.next().ok_or_else(|| ImportError {
        file: node_file.into(),
        line: 0,
        problem: Problem::Syntax("empty file".into()),
    })?;
    let count: usize = number(node_file, hl, header.first(), "the node count")?;
    let dim: usize = number(node_file, hl, header.get(1), "the dimension")?;
    if dim != 3 {
        return Err(ImportError {
            file: node_file.into(),
            line: hl,
            problem: Problem::Syntax(format!("dimension {dim}, not 3")),
        });
    }
    let mut nodes = Vec::with_capacity(count.min(1 << 20));
    let mut base = None;
    for (line, f) in it.by_ref().take(count) {
        let tag: i64 = number(node_file, line, f.first(), "a node index")?;
        let b = *base.get_or_insert(tag);
        if tag < b {
            return Err(ImportError {
                file: node_file.into(),
                line,
                problem: Problem::IndexOutOfRange(tag),
            });
        }
        let mut p = [0.0f64; 3];
        for (a, c) in p.iter_mut().enumerate() {
            *c = number(node_file, line, f.get(1 + a), "a coordinate")?;
        }
        nodes.push((tag, p, line));
    }
    if nodes.len() != count {
        return Err(ImportError {
            file: node_file.into(),
            line: hl,
            problem: Problem::Syntax(format!(
                "header says {count} nodes, the file has {}",
                nodes.len()
            )),
        });
    }
    let base = base.unwrap_or(0);
    let text = read(ele_file)?;
    let mut it = lines(&text);
    let (hl, header) = it.next().ok_or_else(|| ImportError {
        file: ele_file.into(),
        line: 0,
        problem: Problem::Syntax("empty file".into()),
    })?;
    let count: usize = number(ele_file, hl, header.first(), "the tetrahedron count")?;
    let per: usize = number(ele_file, hl, header.get(1), "nodes per tetrahedron")?;
    if per != 4 && per != 10 {
        return Err(ImportError {
            file: ele_file.into(),
            line: hl,
            problem: Problem::Syntax(format!("{per} nodes per element, not 4 or 10")),
        });
    }
    let mut tets = Vec::with_capacity(count.min(1 << 20));
    for (line, f) in it.take(count) {
        let mut t = [0i64; 4];
        for (a, c) in t.iter_mut().enumerate() {
            *c = number(ele_file, line, f.get(1 + a), "a node index")?;
            if *c < base {
                return Err(ImportError {
                    file: ele_file.into(),
                    line,
                    problem: Problem::IndexOutOfRange(*c),
                });
            }
        }
        tets.push((t, line));
    }
    if tets.len() != count {
        return Err(ImportError {
            file: ele_file.into(),
            line: hl,
            problem: Problem::Syntax(format!(
                "header says {count} tetrahedra, the file has {}",
                tets.len()
            )),
        });
    }
    assemble(Raw { nodes, tets }, node_file, ele_file, limits)
}

/// Reads a gmsh 4.1 mesh, ASCII or binary, through the `mshio` crate: every node block, and the
/// 4-node tetrahedra of every element block (others, such as boundary triangles, are skipped).
/// mshio reports no line numbers (a binary file has none), so errors name the file as a whole
/// (line 0) and say what is wrong.
pub fn read_gmsh(file: &Path, limits: Limits) -> Result<Imported, ImportError> {
    let whole = |problem| gmsh_error(file, problem);
    let (_, msh) = parse_gmsh(file)?;
    let data = msh.data;
    let node_section = data
        .nodes
        .ok_or_else(|| whole(Problem::Syntax("no $Nodes section".into())))?;
    let tag = |t: u64| i64::try_from(t).unwrap_or(i64::MAX);
    let nodes = tagged_nodes(&node_section)
        .into_iter()
        .map(|(t, p)| (tag(t), p, 0))
        .collect();
    let mut tets = Vec::new();
    let mut surfaces = 0;
    for block in data.elements.iter().flat_map(|e| &e.element_blocks) {
        if block.element_type != mshio::ElementType::Tet4 {
            // A volume of another element is refused by name; lower dimensions (boundary
            // triangles, lines, points) are skipped.
            if block.entity_dim == 3 {
                return Err(whole(Problem::Syntax(unsupported(
                    block.element_type,
                    block.elements.len(),
                ))));
            }
            surfaces += block.elements.len();
            continue;
        }
        for e in &block.elements {
            let mut t = [0i64; 4];
            for (c, n) in t.iter_mut().zip(&e.nodes) {
                *c = tag(*n);
            }
            tets.push((t, 0));
        }
    }
    if tets.is_empty() {
        return Err(whole(Problem::Syntax(format!(
            "no tetrahedra: {surfaces} elements of lower dimension only (a mesh exported with a Physical Surface and no Physical Volume has none: add a Physical Volume, or save all elements)"
        ))));
    }
    assemble(Raw { nodes, tets }, file, file, limits)
}

/// An error about a gmsh file as a whole: mshio reports no line numbers (line 0).
fn gmsh_error(file: &Path, problem: Problem) -> ImportError {
    ImportError {
        file: file.into(),
        line: 0,
        problem,
    }
}

/// A parsed gmsh file: sizes as u64, integers as i32, coordinates as f64.
type Msh = mshio::MshFile<u64, i32, f64>;

/// Reads and parses a gmsh 4.1 file; returns its bytes too (mshio skips `$PhysicalNames`).
fn parse_gmsh(file: &Path) -> Result<(Vec<u8>, Msh), ImportError> {
    let whole = |problem| gmsh_error(file, problem);
    let bytes =
        std::fs::read(file).map_err(|e| whole(Problem::Syntax(format!("cannot read: {e}"))))?;
    // mshio's message is a chain, outermost first ("During parsing ...", then the section,
    // the element and what was wrong), then a hex dump: the chain is kept, on one line.
    let msh = mshio::parse_msh_bytes(&bytes).map_err(|e| {
        let text = e.to_string();
        let chain: Vec<&str> = text
            .lines()
            .map(|l| l.trim().trim_end_matches([',', ':']))
            .take_while(|l| !l.starts_with("Hex dump"))
            .filter(|l| !l.is_empty())
            .collect();
        whole(Problem::Syntax(format!(
            "not a gmsh 4.1 mesh (ASCII or binary): {}",
            chain.join(": ")
        )))
    })?;
    Ok((bytes, msh))
}

/// Every node of a `$Nodes` section with its tag, in file order.
fn tagged_nodes(section: &mshio::Nodes<u64, i32, f64>) -> Vec<(u64, [f64; 3])> {
    let mut out = Vec::new();
    // Dense tags are not stored by mshio: they run from the smallest tag in file order.
    let mut dense = section.min_node_tag;
    for block in &section.node_blocks {
        let mut tags = vec![0u64; block.nodes.len()];
        match &block.node_tags {
            Some(map) => {
                for (t, &k) in map {
                    if let Some(slot) = tags.get_mut(k) {
                        *slot = *t;
                    }
                }
            }
            None => {
                for slot in tags.iter_mut() {
                    *slot = dense;
                    dense += 1;
                }
            }
        }
        for (n, t) in block.nodes.iter().zip(tags) {
            out.push((t, [n.x, n.y, n.z]));
        }
    }
    out
}

/// A gmsh physical group: what `--pin-group` pins.
#[derive(Clone, Debug, PartialEq)]
pub struct PhysicalGroup {
    /// Its dimension: 0 points, 1 curves, 2 surfaces, 3 volumes.
    pub dim: i32,
    /// Its tag.
    pub tag: i32,
    /// Its name, from `$PhysicalNames`, if it has one.
    pub name: Option<String>,
    /// The positions, in the file's units, of the nodes of its elements, each once.
    pub nodes: Vec<[f32; 3]>,
}

impl fmt::Display for PhysicalGroup {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = ["point", "curve", "surface", "volume"]
            .get(self.dim as usize)
            .unwrap_or(&"entity");
        match &self.name {
            Some(n) => write!(f, "{n:?} ({kind} {})", self.tag),
            None => write!(f, "{} ({kind}, no name)", self.tag),
        }
    }
}

/// The physical groups of a gmsh 4.1 file, ASCII or binary, with the nodes of the elements
/// of each: those of every entity whose physical tags name it (`$Entities`), their names from
/// `$PhysicalNames`. Sorted by dimension and tag.
pub fn read_gmsh_groups(file: &Path) -> Result<Vec<PhysicalGroup>, ImportError> {
    let (bytes, msh) = parse_gmsh(file)?;
    let data = msh.data;
    // As `assemble` converts them, so that a group's positions are the mesh's, bit for bit.
    let positions: HashMap<u64, [f32; 3]> = data
        .nodes
        .iter()
        .flat_map(tagged_nodes)
        .map(|(t, p)| (t, p.map(|c| c as f32)))
        .collect();
    // (dimension, entity tag) -> physical tags.
    let mut physical: HashMap<(i32, i32), Vec<i32>> = HashMap::new();
    if let Some(e) = &data.entities {
        let points = e.points.iter().map(|x| ((0, x.tag), &x.physical_tags));
        let curves = e.curves.iter().map(|x| ((1, x.tag), &x.physical_tags));
        let surfaces = e.surfaces.iter().map(|x| ((2, x.tag), &x.physical_tags));
        let volumes = e.volumes.iter().map(|x| ((3, x.tag), &x.physical_tags));
        for (key, tags) in points.chain(curves).chain(surfaces).chain(volumes) {
            physical.insert(key, tags.clone());
        }
    }
    let names = physical_names(&bytes);
    let mut groups: HashMap<(i32, i32), HashSet<u64>> = HashMap::new();
    for (dim, tag) in names.keys() {
        groups.entry((*dim, *tag)).or_default();
    }
    for block in data.elements.iter().flat_map(|e| &e.element_blocks) {
        let key = (block.entity_dim, block.entity_tag);
        for &p in physical.get(&key).into_iter().flatten() {
            let nodes = groups.entry((block.entity_dim, p.abs())).or_default();
            for e in &block.elements {
                nodes.extend(e.nodes.iter().copied());
            }
        }
    }
    let mut out: Vec<PhysicalGroup> = groups
        .into_iter()
        .map(|((dim, tag), nodes)| {
            let mut tags: Vec<u64> = nodes.into_iter().collect();
            tags.sort_unstable();
            PhysicalGroup {
                dim,
                tag,
                name: names.get(&(dim, tag)).cloned(),
                nodes: tags
                    .iter()
                    .filter_map(|t| positions.get(t).copied())
                    .collect(),
            }
        })
        .collect();
    out.sort_by_key(|g| (g.dim, g.tag));
    Ok(out)
}

/// `$PhysicalNames`: `(dimension, tag) -> name`. The section is text in binary files too.
fn physical_names(bytes: &[u8]) -> HashMap<(i32, i32), String> {
    let text = String::from_utf8_lossy(bytes);
    let mut names = HashMap::new();
    let Some(start) = text.find("$PhysicalNames") else {
        return names;
    };
    let section = &text[start..];
    let section = &section[..section.find("$EndPhysicalNames").unwrap_or(section.len())];
    for line in section.lines().skip(2) {
        let mut parts = line.trim().splitn(3, char::is_whitespace);
        let (Some(dim), Some(tag), Some(name)) = (parts.next(), parts.next(), parts.next()) else {
            continue;
        };
        if let (Ok(dim), Ok(tag)) = (dim.parse(), tag.parse()) {
            names.insert((dim, tag), name.trim().trim_matches('"').to_string());
        }
    }
    names
}

/// What a volume block of `count` elements of `kind` other than 4-node tetrahedra is.
fn unsupported(kind: mshio::ElementType, count: usize) -> String {
    use mshio::ElementType as E;
    let what = match kind {
        E::Tet10 | E::Tet20 | E::Tet35 | E::Tet56 => "higher-order tetrahedra: mesh with -order 1",
        E::Hex8 | E::Hex27 | E::Hex20 => "hexahedra",
        E::Pri6 | E::Pri18 | E::Pri15 => "prisms",
        E::Pyr5 | E::Pyr14 | E::Pyr13 => "pyramids",
        _ => "volume elements of another kind",
    };
    format!("{count} {kind:?} elements ({what}): springmesh takes 4-node tetrahedra (Tet4) only")
}

/// The largest `|i - j|` over the mesh's edges: what reordering shrinks.
pub fn bandwidth(mesh: &Imported) -> usize {
    edges(mesh).iter().map(|(a, b)| b - a).max().unwrap_or(0) as usize
}

fn edges(mesh: &Imported) -> Vec<(u16, u16)> {
    let mut set = HashSet::new();
    for t in &mesh.tetrahedra {
        for a in 0..4 {
            for b in a + 1..4 {
                let (i, j) = (t[a].min(t[b]), t[a].max(t[b]));
                set.insert((i, j));
            }
        }
    }
    let mut v: Vec<_> = set.into_iter().collect();
    v.sort_unstable();
    v
}

/// Reverse Cuthill-McKee: renumbers the nodes breadth-first from a node of least degree,
/// neighbours by increasing degree, then reversed, so that nodes joined by a spring sit close
/// in memory. Returns the reordered mesh.
pub fn reverse_cuthill_mckee(mesh: &Imported) -> Imported {
    let n = mesh.nodes.len();
    let mut adj = vec![Vec::new(); n];
    for (i, j) in edges(mesh) {
        adj[i as usize].push(j as usize);
        adj[j as usize].push(i as usize);
    }
    let mut order = Vec::with_capacity(n);
    let mut placed = vec![false; n];
    while order.len() < n {
        let start = (0..n)
            .filter(|&i| !placed[i])
            .min_by_key(|&i| adj[i].len())
            .unwrap();
        placed[start] = true;
        let mut head = order.len();
        order.push(start);
        while head < order.len() {
            let v = order[head];
            head += 1;
            let mut next: Vec<usize> = adj[v].iter().copied().filter(|&w| !placed[w]).collect();
            next.sort_by_key(|&w| (adj[w].len(), w));
            for w in next {
                placed[w] = true;
                order.push(w);
            }
        }
    }
    order.reverse();
    let mut new_index = vec![0u16; n];
    for (k, &old) in order.iter().enumerate() {
        new_index[old] = k as u16;
    }
    Imported {
        nodes: order.iter().map(|&old| mesh.nodes[old]).collect(),
        tetrahedra: mesh
            .tetrahedra
            .iter()
            .map(|t| t.map(|i| new_index[i as usize]))
            .collect(),
        reoriented: mesh.reoriented.clone(),
    }
}
