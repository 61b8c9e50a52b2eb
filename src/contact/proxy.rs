//! The proxy (god-object: Zilles & Salisbury 1995; Ruspini, Kolarov & Khatib 1997; CHAI3D's
//! finger-proxy): the point of the deformed surface the tool presses on, kept on the surface
//! while the tool is inside it.
//!
//! Out of contact, a scan of the boundary's triangles (one distance each, `O(B)`) finds the
//! one whose first corner is nearest the tool centre, and a walk from it the surface point
//! nearest the tool; a contact when the sphere reaches it from outside. In contact, the same
//! walk from the last contact triangle, across edges and around vertices, at most
//! [`MAX_WALK`] steps of at most [`MAX_VALENCE`] triangles each: the proxy slides over the
//! surface and never jumps through the tissue, and the work is bounded whatever the mesh. The
//! contact ends when the sphere no longer reaches the surface.
//!
//! The worst case a tick, out of contact: `B` distances, then a walk (`MAX_WALK x
//! MAX_VALENCE` closest points), the shading (`3 MAX_VALENCE` face normals) and the reaction's
//! patch (`3 MAX_VALENCE` triangles, each node found among at most `G`, or `G MAX_VALENCE`
//! triangles under a [`reach`](ProxySettings::reach)); in contact, the same less the `B`
//! distances, and on the tick a contact ends from deeper than [`DOUBTED`] or without the
//! tool leaving through its plane, `B` solid angles (the winding number, which tells a tool
//! the tissue has closed over from one that left). The Cortex-M4F's count of the coarse
//! lobe's tick of first contact (196 triangles) is in docs/firmware.md
//! (`firmware/stm32f405/report.sh` writes it). A solid angle costs more than a distance
//! (three square roots and a division each), and no firmware run counts that tick yet.
//!
//! Force shading (Morgenbesser & Srinivasan 1996): the force's direction is the normal
//! interpolated from the contact triangle's vertex normals (each the area-weighted sum of the
//! face normals around it), so a faceted surface feels smooth across its edges.
//!
//! Coulomb friction, off by default (CHAI3D's finger-proxy, after Salisbury, Brock, Massie,
//! Swarup & Zilles 1995): an anchor on the surface, tied to the tissue by barycentric weights,
//! holds the proxy back. The device feels the coupling stiffness times the tangential offset
//! from the anchor to the contact point; while that is within `static_friction` times the
//! normal force the anchor sticks, and past it the anchor slides after the contact point to
//! where the force is `dynamic_friction` times the normal force, and keeps sliding at that
//! force until the tool comes to rest within it. The mesh feels the opposite,
//! dragged along. About forty flops and a square root a tick; on a tick it slides, some sixty
//! more and four divisions.

use crate::contact::boundary::{Boundary, NO_NEIGHBOUR};
use crate::math::Vec3;

/// Walk steps a tick, at most: each crosses an edge or goes round a vertex. A tool sliding at
/// 0.1 m/s moves 0.1 mm a 1 ms tick, where boundary edges are millimetres long.
pub const MAX_WALK: usize = 8;
/// Triangles visited around a vertex, at most: for its normal and for the walk.
pub const MAX_VALENCE: usize = 16;

/// The least radius of a wide reaction ([`ProxySettings::reach`] above 0), in longest edges
/// of the contact triangle: a shorter reach is widened to it, so that the patch always takes
/// in the contact triangle's neighbours. The radius then follows the contact triangle, and
/// jumps at its edges, wherever a triangle's `PATCH` longest edges exceed the reach: a reach
/// of at least `PATCH` of the surface's longest edge keeps the patch continuous.
pub const PATCH: f32 = 2.5;

/// A neighbour's share of a vertex's stencil, against the vertex's own 1.
///
/// A reaction on the contact triangle's corners alone is a point load, and a coarse mesh is
/// several times softer under a point load at a node than between nodes (on the coarse
/// lobe's top, in a development run with the corners alone: 0.025 N at a node against
/// 0.115 N at a centroid, 4 mm in), which a user feels as soft spots. The patch, by default,
/// is instead the blend, by the contact point's barycentric weights, of its triangle's
/// corners' stencils: a corner and its neighbours on the surface, the corner weighted 1 and
/// each neighbour this much, normalised. 4 mm in, the coarse lobe's top is then 0.65 to 1.20
/// of its mean stiffness (`cargo test --release -p springmesh-host-tests --test proxy`).
///
/// A stencil is the vertex's own, whichever triangle the contact is on, so the patch is
/// continuous as the contact point crosses an edge (the corner left behind has weight 0 on
/// both sides) or a vertex. A patch that jumps there rings the tissue under a tool held
/// still, on and on: up to 66 mN of swing at about 30 Hz on the coarse lobe at the largest
/// coupling the settings accept, with the patch of earlier versions (a radius taken from the
/// contact triangle, cut at 16 nodes). The same test holds the swing of a held tool under
/// 1 mN and dying out. The price: the surface is felt at the mesh's resolution, so a coarse
/// mesh feels stiffer than a fine one would, unless [`ProxySettings::reach`] gives both the
/// same patch in metres.
pub const NEIGHBOUR_SHARE: f32 = 0.7;

/// How the proxy renders the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ProxySettings {
    /// The force along the contact triangle's own normal, so that the facets are felt, not
    /// along the normal interpolated from the vertex normals (force shading, the default).
    /// `false` by default, so that a probe's default settings are zero bits (`.bss`).
    pub faceted: bool,
    /// Coefficient of static friction (1): the tangential force, as a share of the normal
    /// force, up to which the proxy sticks. 0 (no friction) by default.
    pub static_friction: f32,
    /// Coefficient of dynamic friction (1), at most `static_friction`: the tangential force,
    /// as a share of the normal force, while the proxy slides. 0 by default.
    pub dynamic_friction: f32,
    /// The reaction's reach (m). 0, the default, for the mesh's own patch: the contact
    /// triangle's corners and their neighbours ([`NEIGHBOUR_SHARE`]). Above 0, every surface
    /// node within the wider of `reach` and [`PATCH`] longest edges, walked ring by ring,
    /// up to the probe's `G` nodes (a patch cut at `G` is reported each tick by
    /// [`Probe::saturated`](crate::Probe::saturated)): a reach in metres makes the feel the tissue's rather than
    /// the mesh's, and the coarse and the 840-node lobe agree under the same one
    /// (docs/haptics.md).
    pub reach: f32,
}

impl ProxySettings {
    /// Shaded, no friction.
    pub const DEFAULT: ProxySettings = ProxySettings {
        faceted: false,
        static_friction: 0.0,
        dynamic_friction: 0.0,
        reach: 0.0,
    };

    /// Refuses a coefficient of friction that is negative or not finite, or a dynamic one
    /// above the static one (`OutOfRange(Param::Friction)`), and a reach that is negative or
    /// not finite (`OutOfRange(Param::Reach)`).
    ///
    /// ```
    /// use springmesh::contact::ProxySettings;
    /// use springmesh::{Error, Param};
    /// let rubbery = ProxySettings { static_friction: 0.6, dynamic_friction: 0.4, ..ProxySettings::DEFAULT };
    /// assert_eq!(rubbery.check(), Ok(()));
    /// let odd = ProxySettings { dynamic_friction: 0.8, ..rubbery };
    /// assert_eq!(odd.check(), Err(Error::OutOfRange(Param::Friction)));
    /// let far = ProxySettings { reach: f32::INFINITY, ..ProxySettings::DEFAULT };
    /// assert_eq!(far.check(), Err(Error::OutOfRange(Param::Reach)));
    /// ```
    pub fn check(&self) -> Result<(), crate::Error> {
        let (s, d) = (self.static_friction, self.dynamic_friction);
        if !(s.is_finite() && d.is_finite() && s >= 0.0 && d >= 0.0 && d <= s) {
            Err(crate::Error::OutOfRange(crate::Param::Friction))
        } else if !(self.reach.is_finite() && self.reach >= 0.0) {
            Err(crate::Error::OutOfRange(crate::Param::Reach))
        } else {
            Ok(())
        }
    }

    /// Whether the proxy has friction.
    pub fn friction(&self) -> bool {
        self.static_friction > 0.0
    }
}

/// Where friction holds the proxy: a point tied to the tissue by barycentric weights (which
/// may leave the triangle's edges: the plane of its corners carries it).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Anchor {
    /// The nodes the anchor moves with.
    pub corners: [u16; 3],
    /// Its barycentric weights (1) on them.
    pub weights: [f32; 3],
    /// Whether it slid on the last tick: then the dynamic share bounds the force until the
    /// tool comes to rest within it (CHAI3D's finger-proxy), so a steady slide is felt at
    /// the dynamic share, not as stick-slip between the two.
    pub sliding: bool,
}

impl Anchor {
    /// No anchor: zero bits, so that a probe in a `static` stays in `.bss`.
    pub const NONE: Anchor = Anchor {
        corners: [0; 3],
        weights: [0.0; 3],
        sliding: false,
    };

    /// Its position (m) on the deformed surface; `None` for a corner outside `x`.
    pub fn position(&self, x: &[Vec3]) -> Option<Vec3> {
        let mut p = Vec3::ZERO;
        for (&i, w) in self.corners.iter().zip(self.weights) {
            p += *x.get(i as usize)? * w;
        }
        Some(p)
    }
}

/// The barycentric weights of `q` in the plane of triangle `abc` (Ericson, Real-Time Collision
/// Detection, 3.4): outside the triangle some are negative. A degenerate triangle gives its
/// first corner.
pub(crate) fn weights(q: Vec3, [a, b, c]: [Vec3; 3]) -> [f32; 3] {
    let (v0, v1, v2) = (b - a, c - a, q - a);
    let (d00, d01, d11) = (v0.dot(v0), v0.dot(v1), v1.dot(v1));
    let (d20, d21) = (v2.dot(v0), v2.dot(v1));
    let denom = d00 * d11 - d01 * d01;
    if denom.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
        return [1.0, 0.0, 0.0];
    }
    let v = (d11 * d20 - d01 * d21) / denom;
    let w = (d00 * d21 - d01 * d20) / denom;
    [1.0 - v - w, v, w]
}

/// Coulomb friction at contact `c` (point `point`, m) under a normal force `normal_force`
/// (N) for a coupling `stiffness` (N/m): the anchor after this tick and the tangential force
/// (N) the mesh feels (the device the opposite). `anchor` is the last tick's, `None` at
/// first contact.
pub(crate) fn friction(
    settings: &ProxySettings,
    x: &[Vec3],
    c: &Contact,
    point: Vec3,
    normal_force: f32,
    stiffness: f32,
    anchor: Option<Anchor>,
) -> (Anchor, Vec3) {
    let here = Anchor {
        corners: c.corners,
        weights: c.weights,
        sliding: false,
    };
    let held = anchor.and_then(|a| a.position(x)).unwrap_or(point);
    let n = c.normal;
    let d = point - held;
    let offset = d - n * d.dot(n);
    let length = offset.length();
    let share = match anchor {
        Some(a) if a.sliding => settings.dynamic_friction,
        _ => settings.static_friction,
    };
    if stiffness * length <= share * normal_force {
        let stuck = Anchor {
            sliding: false,
            ..anchor.unwrap_or(here)
        };
        return (stuck, offset * stiffness);
    }
    // Slides: the anchor follows to where the force is the dynamic friction's.
    let reach = settings.dynamic_friction * normal_force / stiffness;
    let kept = offset * (reach / length);
    let to = point - kept;
    let corners = c
        .corners
        .map(|i| x.get(i as usize).copied().unwrap_or(point));
    let slid = Anchor {
        corners: c.corners,
        weights: weights(to, corners),
        sliding: true,
    };
    (slid, kept * stiffness)
}

impl Default for ProxySettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Where the tool touches the surface.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Contact {
    /// The contact triangle.
    pub triangle: u16,
    /// Its corners' nodes.
    pub corners: [u16; 3],
    /// Barycentric weights (1) of the contact point in it.
    pub weights: [f32; 3],
    /// The contact point on the deformed surface (m).
    pub point: Vec3,
    /// The unit outward normal the force follows (shaded or the triangle's own).
    pub normal: Vec3,
    /// How far the tool's sphere reaches past the surface (m), > 0 in contact.
    pub depth: f32,
}

/// Which part of a triangle its closest point lies on.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Region {
    Face,
    /// Edge `e`, from corner `e` to corner `e + 1`.
    Edge(usize),
    /// Corner `k`.
    Vertex(usize),
}

/// The closest point of triangle `abc` to `p`, as barycentric weights, and where it lies
/// (Ericson, Real-Time Collision Detection, 5.1.5). Degenerate triangles give a corner.
fn closest(p: Vec3, [a, b, c]: [Vec3; 3]) -> ([f32; 3], Region) {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ([1.0, 0.0, 0.0], Region::Vertex(0));
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return ([0.0, 1.0, 0.0], Region::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return ([1.0 - v, v, 0.0], Region::Edge(0));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return ([0.0, 0.0, 1.0], Region::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return ([1.0 - w, 0.0, w], Region::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return ([0.0, 1.0 - w, w], Region::Edge(1));
    }
    let denom = va + vb + vc;
    if denom.partial_cmp(&0.0) != Some(core::cmp::Ordering::Greater) {
        return ([1.0, 0.0, 0.0], Region::Vertex(0));
    }
    let (v, w) = (vb / denom, vc / denom);
    ([1.0 - v - w, v, w], Region::Face)
}

fn at([a, b, c]: [Vec3; 3], w: [f32; 3]) -> Vec3 {
    a * w[0] + b * w[1] + c * w[2]
}

/// The triangle's area vector: outward, twice its area long.
fn area([a, b, c]: [Vec3; 3]) -> Vec3 {
    (b - a).cross(c - a)
}

fn unit(v: Vec3) -> Vec3 {
    let l = v.length();
    if l > 0.0 && l.is_finite() {
        v * (1.0 / l)
    } else {
        Vec3::ZERO
    }
}

/// The corner of `tri` that is node `v`.
fn corner(tri: [u16; 3], v: u16) -> Option<usize> {
    // Constants, not a search, so that every index taken from it is seen to be below 3.
    if tri[0] == v {
        Some(0)
    } else if tri[1] == v {
        Some(1)
    } else if tri[2] == v {
        Some(2)
    } else {
        None
    }
}

/// Calls `visit` for the triangles around node `v` (a corner of `t`), `t` first: forward
/// through the edges leaving `v`, then, if a rim stopped that, backward from `t`. At most
/// [`MAX_VALENCE`] triangles.
fn around(boundary: &Boundary<'_>, t: u16, v: u16, mut visit: impl FnMut(u16)) {
    let (tris, across) = (boundary.triangles(), boundary.neighbours());
    visit(t);
    let mut seen = 1;
    let mut cur = t;
    let mut open = false;
    while seen < MAX_VALENCE {
        let Some((k, across)) = tris
            .get(cur as usize)
            .and_then(|&tri| corner(tri, v))
            .zip(across.get(cur as usize))
        else {
            return;
        };
        let next = across[k];
        if next == t {
            return;
        }
        if next == NO_NEIGHBOUR {
            open = true;
            break;
        }
        visit(next);
        seen += 1;
        cur = next;
    }
    if !open {
        return;
    }
    cur = t;
    while seen < MAX_VALENCE {
        let Some((k, across)) = tris
            .get(cur as usize)
            .and_then(|&tri| corner(tri, v))
            .zip(across.get(cur as usize))
        else {
            return;
        };
        let prev = across[(k + 2) % 3];
        if prev == NO_NEIGHBOUR || prev == t {
            return;
        }
        visit(prev);
        seen += 1;
        cur = prev;
    }
}

/// The unit normal at node `v` (a corner of `t`): the area-weighted sum of the face normals
/// around it.
fn vertex_normal(boundary: &Boundary<'_>, x: &[Vec3], t: u16, v: u16) -> Vec3 {
    let mut sum = Vec3::ZERO;
    around(boundary, t, v, |u| {
        if let Some(c) = boundary.corners(u, x) {
            sum += area(c);
        }
    });
    unit(sum)
}

/// The contact at the closest point `w` of triangle `t` to the tool (centre `p`, radius `r`,
/// m), lying on `region` of it; its depth is 0 or less when the sphere does not reach the
/// surface there (a centre behind the surface reaches past it by r and its distance). Its
/// normal is `shaded` where given, the face's own else.
///
/// Behind or in front is told by the closest feature's pseudo-normal (Baerentzen & Aanaes
/// 2005): the face's normal on the face, the sum of its two faces' across an edge, the
/// area-weighted sum around a vertex (the shaded normal there, whose weights are the
/// vertex's alone). A face's own normal tells it wrongly past an edge or a vertex where the
/// surface folds, as it does around a tool pressed deep: a centre behind the tissue then
/// read as in front and out of reach, and the contact was lost 6 to 9 mm in. `Region::Face`
/// for first contact, from outside, where the surface has not folded: the face's.
fn contact(
    boundary: &Boundary<'_>,
    x: &[Vec3],
    (t, w, region): (u16, [f32; 3], Region),
    (p, r): (Vec3, f32),
    shaded: Option<Vec3>,
) -> Option<Contact> {
    let corners = boundary.corners(t, x)?;
    let tri = *boundary.triangles().get(t as usize)?;
    let point = at(corners, w);
    let face = unit(area(corners));
    let pseudo = match region {
        Region::Face => face,
        Region::Edge(e) => {
            let across = boundary
                .neighbours()
                .get(t as usize)
                .and_then(|n| n.get(e))
                .and_then(|&u| boundary.corners(u, x));
            face + across.map_or(Vec3::ZERO, |c| unit(area(c)))
        }
        Region::Vertex(k) => shaded.unwrap_or_else(|| vertex_normal(boundary, x, t, tri[k.min(2)])),
    };
    let d = p - point;
    let gap = d.length();
    // Outside the surface the sphere reaches it when it is nearer than r; behind it, it
    // reaches past it by r plus the distance.
    let depth = if d.dot(pseudo) >= 0.0 {
        r - gap
    } else {
        r + gap
    };
    Some(Contact {
        triangle: t,
        corners: tri,
        weights: w,
        point,
        normal: shaded.unwrap_or(face),
        depth,
    })
}

/// The shaded normal at weights `w` of triangle `t` when `settings` shade: the vertex
/// normals of its corners interpolated by the weights; `None` where they cancel or the
/// settings are faceted.
fn shading(
    boundary: &Boundary<'_>,
    x: &[Vec3],
    t: u16,
    w: [f32; 3],
    settings: &ProxySettings,
) -> Option<Vec3> {
    if settings.faceted {
        return None;
    }
    let tri = *boundary.triangles().get(t as usize)?;
    let n = unit((0..3).fold(Vec3::ZERO, |s, k| {
        s + vertex_normal(boundary, x, t, tri[k]) * w[k]
    }));
    (n != Vec3::ZERO).then_some(n)
}

/// First contact: from the triangle whose first corner is nearest the tool centre `p` (one
/// distance a triangle, `O(B)`), the walk to the surface point nearest `p`; a contact when
/// the sphere (radius `r`) reaches the surface there from outside. The walk finds the
/// nearest point of the surface around that corner, which is the surface's nearest point
/// wherever the tool is nearer one side of the tissue than the other.
///
/// From inside too when `inside`: a tool that entered the surface and lost it without
/// coming out (the surface folded or turned inside out round it) finds it again, its force
/// coming back within the slew. A tool that starts inside is not pushed out.
pub(crate) fn find(
    boundary: &Boundary<'_>,
    x: &[Vec3],
    (p, r): (Vec3, f32),
    inside: bool,
    settings: &ProxySettings,
) -> Result<Contact, Miss> {
    let mut start: Option<(u16, f32)> = None;
    for (t, tri) in boundary.triangles().iter().enumerate() {
        let Some(a) = x.get(tri[0] as usize) else {
            continue;
        };
        let d2 = (p - *a).length_squared();
        if start.is_none_or(|s| d2 < s.1) {
            start = Some((t as u16, d2));
        }
    }
    let (t, w, _) = start
        .and_then(|s| walk(boundary, x, s.0, p))
        .ok_or(Miss::Clear)?;
    let c = contact(boundary, x, (t, w, Region::Face), (p, r), None).ok_or(Miss::Clear)?;
    // Entering from outside: the centre in front of the surface.
    let behind = (p - c.point).dot(c.normal) < 0.0;
    if behind && !inside {
        return Err(Miss::Inside);
    }
    if !reaches(c.depth) {
        return Err(if behind { Miss::Inside } else { Miss::Clear });
    }
    Ok(Contact {
        normal: shading(boundary, x, t, w, settings).unwrap_or(c.normal),
        ..c
    })
}

/// Why [`find`] found no contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Miss {
    /// The tool is in front of the surface, and the sphere does not reach it.
    Clear,
    /// The tool's centre is behind the surface: inside the tissue.
    Inside,
}

/// The depth, in tool radii, past which a contact that ends in one tick is doubted and the
/// tool's centre tested for being inside the tissue (its winding number): a tool lifted off reaches
/// less far past the surface each tick, and lets go from a few tenths of a millimetre at most
/// at haptic speeds.
pub const DOUBTED: f32 = 0.25;

/// Contact kept: from the last contact's triangle, the walk to the surface point nearest the
/// tool centre `p`; `None` when the sphere (radius `r`) no longer reaches it, there nor along
/// the force's normal, and either it has come out through the last contact's plane from a
/// contact under [`DOUBTED`] deep (a tool lifted off) or it is not [`embedded`] in the tissue.
pub(crate) fn track(
    boundary: &Boundary<'_>,
    x: &[Vec3],
    last: &Contact,
    p: Vec3,
    r: f32,
    settings: &ProxySettings,
) -> Option<Contact> {
    let (t, w, region) = walk(boundary, x, last.triangle, p)?;
    let shaded = shading(boundary, x, t, w, settings);
    let c = contact(boundary, x, (t, w, region), (p, r), shaded)?;
    // Kept while the force pushes: the sphere's reach along the normal the force follows
    // may exceed its reach to the nearest point where the surface folds round the tool.
    let depth = c.depth.max(r - (p - c.point).dot(c.normal));
    if reaches(depth) {
        Some(Contact { depth, ..c })
    } else if last.depth > DOUBTED * r || reaches(r - (p - last.point).dot(last.normal)) {
        embedded(boundary, x, &c, (p, r))
    } else {
        None
    }
}

/// The boundary's winding number about `p`: the solid angles of its outward triangles, summed
/// (Van Oosterom and Strackee 1983), over a whole turn: 1 inside a closed surface and 0
/// outside, however the surface has folded, each angle's arctangent to within
/// [`ATAN2_ERROR`]: only the half between them is asked of it.
///
/// [`ATAN2_ERROR`]: crate::math::ATAN2_ERROR
pub(crate) fn winding(boundary: &Boundary<'_>, x: &[Vec3], p: Vec3) -> f32 {
    let mut sum = 0.0;
    for t in 0..boundary.triangles().len() {
        let Some([a, b, c]) = boundary.corners(t as u16, x) else {
            continue;
        };
        let (a, b, c) = (a - p, b - p, c - p);
        let (la, lb, lc) = (a.length(), b.length(), c.length());
        let num = a.dot(b.cross(c));
        let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
        sum += crate::math::atan2(num, den);
    }
    sum * (0.5 / core::f32::consts::PI)
}

/// The contact of a tool whose centre `p` is inside the tissue where the walk found the surface
/// in front of it and out of reach (`c`): the tissue folded, or turned inside out, and closed
/// over a small tool pressed deep, so the nearest surface is a fold. Inside by the boundary's
/// [`winding`] number, the tool is pushed toward that nearest surface point, the way out, as
/// deep as the radius and the distance, and the proxy stays on the surface. Pressed straight
/// down with a 2 mm tool to 15 mm, the walk alone let go and never found the surface again in
/// one press of 57 on the coarse lobe and three of 13 on the 840-node one (`--test safety`).
/// `None` outside.
fn embedded(
    boundary: &Boundary<'_>,
    x: &[Vec3],
    c: &Contact,
    (p, r): (Vec3, f32),
) -> Option<Contact> {
    if winding(boundary, x, p) < 0.5 {
        return None;
    }
    let out = c.point - p;
    let normal = unit(out);
    Some(Contact {
        normal: if normal == Vec3::ZERO {
            c.normal
        } else {
            normal
        },
        depth: r + out.length(),
        ..*c
    })
}

/// Whether a sphere that reaches `depth` (m) past the surface touches it: above 0, not NaN.
fn reaches(depth: f32) -> bool {
    depth.partial_cmp(&0.0) == Some(core::cmp::Ordering::Greater)
}

/// From triangle `from`, the descent to the surface point nearest `p`: across the edge or
/// round the vertex the nearest point lies on, while that brings it nearer, at most
/// [`MAX_WALK`] steps. The triangle and the point's weights in it.
fn walk(
    boundary: &Boundary<'_>,
    x: &[Vec3],
    from: u16,
    p: Vec3,
) -> Option<(u16, [f32; 3], Region)> {
    let nearest = |t: u16| -> Option<([f32; 3], Region, f32)> {
        let c = boundary.corners(t, x)?;
        let (w, region) = closest(p, c);
        Some((w, region, (p - at(c, w)).length_squared()))
    };
    let mut t = from;
    let (mut w, mut region, mut d2) = nearest(t)?;
    for _ in 0..MAX_WALK {
        let (Some(&tri), Some(&across)) = (
            boundary.triangles().get(t as usize),
            boundary.neighbours().get(t as usize),
        ) else {
            break;
        };
        let mut better: Option<(u16, [f32; 3], Region, f32)> = None;
        let mut consider = |u: u16| {
            if u == t || u == NO_NEIGHBOUR {
                return;
            }
            if let Some((wu, ru, du)) = nearest(u) {
                if du < d2 && better.is_none_or(|b| du < b.3) {
                    better = Some((u, wu, ru, du));
                }
            }
        };
        match region {
            Region::Face => break,
            Region::Edge(e) => consider(across.get(e).copied().unwrap_or(NO_NEIGHBOUR)),
            Region::Vertex(k) => {
                if let Some(&v) = tri.get(k) {
                    around(boundary, t, v, &mut consider);
                }
            }
        }
        match better {
            Some((u, wu, ru, du)) => {
                (t, w, region, d2) = (u, wu, ru, du);
            }
            None => break,
        }
    }
    Some((t, w, region))
}

/// The nodes that share the reaction to contact `c` and their shares, into `out` as
/// `(node, (share, 0, 0), 0)` (the probe's coupling slots): each corner's stencil (the
/// corner and its neighbours on the surface, [`NEIGHBOUR_SHARE`]) weighted by the contact
/// point's barycentric weight on it, summed; up to `G` nodes, the corners first, and
/// normalised. The shares are continuous in the contact point: crossing an edge, the corner
/// left behind has weight 0 on both sides, and at a vertex every triangle around it gives
/// that vertex's stencil. At most `3 MAX_VALENCE` triangles visited. [`wide_patch`] under a
/// reach.
pub(crate) fn patch<const G: usize>(
    boundary: &Boundary<'_>,
    c: &Contact,
    out: &mut heapless::Vec<(u16, Vec3, Vec3), G>,
) {
    out.clear();
    let add = |i: u16, w: f32, out: &mut heapless::Vec<(u16, Vec3, Vec3), G>| match out
        .iter_mut()
        .find(|o| o.0 == i)
    {
        Some(o) => o.1.x += w,
        None => {
            let _ = out.push((i, Vec3::new(w, 0.0, 0.0), Vec3::ZERO));
        }
    };
    // The corners first, distinct, into an empty patch.
    for &v in &c.corners {
        let _ = out.push((v, Vec3::ZERO, Vec3::ZERO));
    }
    for (&v, &b) in c.corners.iter().zip(&c.weights) {
        let mut ring: heapless::Vec<u16, MAX_VALENCE> = heapless::Vec::new();
        neighbours(boundary, c.triangle, v, |u| {
            let _ = ring.push(u);
        });
        let own = b / (1.0 + NEIGHBOUR_SHARE * ring.len() as f32);
        add(v, own, out);
        for &u in &ring {
            add(u, NEIGHBOUR_SHARE * own, out);
        }
    }
    normalise(out);
}

/// How many nodes [`patch`] takes at triangle `t`: its corners and their neighbours.
pub(crate) fn patch_size(boundary: &Boundary<'_>, t: u16) -> usize {
    let Some(&tri) = boundary.triangles().get(t as usize) else {
        return 0;
    };
    let mut nodes: heapless::Vec<u16, { 3 + 3 * MAX_VALENCE }> = heapless::Vec::new();
    let mut add = |i: u16| {
        if !nodes.contains(&i) {
            let _ = nodes.push(i);
        }
    };
    for &v in &tri {
        add(v);
    }
    for &v in &tri {
        neighbours(boundary, t, v, &mut add);
    }
    nodes.len()
}

/// Calls `visit` for each neighbour on the surface of node `v`, a corner of triangle `t`:
/// around it, each triangle gives the node after `v`, so every neighbour comes once (an open
/// rim's last one is missed, whichever triangle the walk starts from).
#[inline(always)]
fn neighbours(boundary: &Boundary<'_>, t: u16, v: u16, mut visit: impl FnMut(u16)) {
    let tris = boundary.triangles();
    around(boundary, t, v, |u| {
        if let Some(tri) = tris.get(u as usize) {
            if let Some(k) = corner(*tri, v) {
                visit(tri[(k + 1) % 3]);
            }
        }
    });
}

/// [`patch`] under a [`reach`](ProxySettings::reach) (m) > 0: every surface node within
/// the wider of `reach` and the mesh's own radius of the contact point, walked from the
/// corners ring by ring, each node's neighbours around it, up to `G` nodes and
/// `G MAX_VALENCE` triangles; true when a node within the reach found no room among the `G`
/// (the patch is cut). A neighbour of ring `r` is in ring `r - 1`, `r` or `r + 1`, so
/// it is looked for among the entries from ring `r - 1` on. Out of line, so that the chip's
/// loop, at the mesh's own radius, does not carry it.
#[inline(never)]
pub(crate) fn wide_patch<const G: usize>(
    boundary: &Boundary<'_>,
    x: &[Vec3],
    c: &Contact,
    reach: f32,
    out: &mut heapless::Vec<(u16, Vec3, Vec3), G>,
) -> bool {
    out.clear();
    let Some(corners) = boundary.corners(c.triangle, x) else {
        return false;
    };
    let mut cut = false;
    let rho2 = own_reach2(corners).max(reach * reach);
    // Each node gathered, with a surface triangle it is a corner of, for the walk on.
    let mut through: heapless::Vec<u16, G> = heapless::Vec::new();
    let add = |i: u16,
               t: u16,
               from: usize,
               out: &mut heapless::Vec<(u16, Vec3, Vec3), G>,
               through: &mut heapless::Vec<u16, G>,
               cut: &mut bool| {
        if out.get(from..).is_some_and(|o| o.iter().any(|o| o.0 == i)) {
            return;
        }
        if let Some(w) = x.get(i as usize).and_then(|p| share(*p, c.point, rho2)) {
            if out.push((i, Vec3::new(w, 0.0, 0.0), Vec3::ZERO)).is_ok() {
                let _ = through.push(t);
            } else {
                *cut = true;
            }
        }
    };
    for &v in &c.corners {
        add(v, c.triangle, 0, out, &mut through, &mut cut);
    }
    let tris = boundary.triangles();
    let (mut from, mut ring, mut next) = (0, 0, out.len());
    for k in 0..G {
        if k == next {
            (from, ring, next) = (ring, next, out.len());
        }
        let (Some(&(v, _, _)), Some(&t)) = (out.get(k), through.get(k)) else {
            break;
        };
        around(boundary, t, v, |u| {
            if let Some(tri) = tris.get(u as usize) {
                if let Some(j) = corner(*tri, v) {
                    add(tri[(j + 1) % 3], u, from, out, &mut through, &mut cut);
                }
            }
        });
    }
    normalise(out);
    cut
}

/// The square (m^2) of the mesh's own reach at a contact triangle of corners `c`: [`PATCH`]
/// longest edges.
#[inline(always)]
fn own_reach2(c: [Vec3; 3]) -> f32 {
    let longest = (c[1] - c[0])
        .length_squared()
        .max((c[2] - c[1]).length_squared())
        .max((c[0] - c[2]).length_squared());
    PATCH * PATCH * longest
}

/// The unnormalised share `(1 - d^2 / rho^2)^2` of a node at `p` (m), `d` from the contact
/// point `point`, inside the patch's radius (`rho2`, m^2); `None` outside it.
#[inline(always)]
fn share(p: Vec3, point: Vec3, rho2: f32) -> Option<f32> {
    let d2 = (p - point).length_squared();
    if d2 < rho2 {
        let w = 1.0 - d2 / rho2;
        Some(w * w)
    } else {
        None
    }
}

/// The coupling slots' shares, scaled to sum to 1.
#[inline(always)]
fn normalise<const G: usize>(out: &mut heapless::Vec<(u16, Vec3, Vec3), G>) {
    let total: f32 = out.iter().map(|o| o.1.x).sum();
    if total > 0.0 {
        for o in out.iter_mut() {
            o.1.x /= total;
        }
    }
}
