//! Grid placement of a graph's nodes, by local search.
//!
//! Every node gets its own cell of a grid; bonds are straight lines between
//! cell centres. A placement is scored by a cost that a textbook figure
//! keeps low: crossings, bonds through other nodes' boxes, bonds at sharp
//! angles to each other at a node, long bonds, and slanted bonds (a
//! horizontal or vertical bond is the cheapest; a diagonal costs less than
//! any other slant). Each connected component is seeded greedily (the
//! junction structure first, breadth first from the busiest node, each node
//! in the cheapest free cell beside its placed neighbours; then the
//! elements that hang off a single node, beside it), then, as further
//! starts, smoothed by stress majorisation and snapped back to the grid.
//! Each start is improved by simulated annealing (a node to a nearby cell
//! or swapped with its occupant; a junction with its hanging elements; every
//! node beyond a grid line shifted by one), the cheapest result is kept,
//! turned to the best of its eight grid symmetries (cheapest, then wider
//! than tall, then power flowing to the right and down) and the components
//! are packed left to right. The work is bounded, so a large model gets a
//! rougher layout rather than a long wait.
//!
//! Invariants: no two nodes share a cell; the result depends only on the
//! problem (the random numbers come from a fixed seed), so a model always
//! gets the same picture.

use std::collections::{BTreeSet, HashMap};

/// A placement problem, in pixels.
pub(super) struct Problem<'a> {
    /// The edges as `(tail, head)` node indices; parallel edges allowed, no loops.
    pub edges: &'a [(usize, usize)],
    /// Half the width and half the height of each node's box.
    pub half: &'a [(f64, f64)],
    /// The width and height of a grid cell (larger than every box).
    pub cell: (f64, f64),
}

/// A grid cell: column, row.
pub(super) type Cell = (i32, i32);

/// Cost of a bond per squared length in cells.
const W_LENGTH: f64 = 1.0;
/// Cost of a bond neither horizontal nor vertical.
const W_SLANT: f64 = 0.6;
/// Extra cost of a slanted bond that is not diagonal.
const W_SKEW: f64 = 0.8;
/// Cost of two bonds that cross.
const W_CROSS: f64 = 12.0;
/// Cost of a bond through another node's box.
const W_THROUGH: f64 = 25.0;
/// Cost of two bonds of a node closer than `MIN_ANGLE` radians.
const W_ANGLE: f64 = 6.0;
const MIN_ANGLE: f64 = 0.44;
/// The share of annealing moves that shift a half-plane of nodes (each
/// costs a full evaluation, so only for graphs up to `SHIFT_LIMIT` edges).
const SHIFT_MOVES: f64 = 0.03;
const SHIFT_LIMIT: usize = 400;
/// The share of annealing moves that move a node with its hanging elements.
const STAR_MOVES: f64 = 0.15;
/// Annealing starts per component: the greedy seed, then the stress
/// layout (for components up to `STRESS_LIMIT` nodes) with other random numbers.
const STARTS: usize = 4;
const STRESS_LIMIT: usize = 300;
/// Annealing moves per node and start, at least `MIN_STEPS`; but at most
/// `WORK` moves times edges over all starts, which bounds the time a large
/// model takes (about a second) at the price of a rougher layout.
const STEPS_PER_NODE: usize = 1500;
const MIN_STEPS: usize = 5_000;
const WORK: usize = 8_000_000;
/// The temperatures at the start and the end of annealing (in cost units:
/// a crossing costs `W_CROSS`).
const T_START: f64 = 4.0;
const T_END: f64 = 0.01;
/// Cost of a bond of the junction structure (between two nodes that both
/// have other bonds) neither horizontal nor vertical, instead of `W_SLANT`.
const W_SLANT_CORE: f64 = 2.0;
/// Clearance around a box that a bond passing by must keep, in pixels.
const CLEARANCE: f64 = 4.0;

/// Places every node in a cell of its own.
pub(super) fn place(problem: &Problem) -> Vec<Cell> {
    let n = problem.half.len();
    let mut search = Search::new(problem);
    let mut cells = vec![(0, 0); n];
    let mut column = 0;
    for component in components(n, problem.edges) {
        let placed = search.component(&component);
        let min_x = placed.iter().map(|c| c.0).min().unwrap_or(0);
        let min_y = placed.iter().map(|c| c.1).min().unwrap_or(0);
        let max_x = placed.iter().map(|c| c.0).max().unwrap_or(0);
        for (&node, &(x, y)) in component.iter().zip(&placed) {
            cells[node] = (x - min_x + column, y - min_y);
        }
        column += max_x - min_x + 2;
    }
    cells
}

/// The connected components, each sorted, in order of their first node.
fn components(n: usize, edges: &[(usize, usize)]) -> Vec<Vec<usize>> {
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for &(a, b) in edges {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            parent[ra.max(rb)] = ra.min(rb);
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut group_of: HashMap<usize, usize> = HashMap::new();
    for node in 0..n {
        let root = find(&mut parent, node);
        let index = *group_of.entry(root).or_insert_with(|| {
            groups.push(Vec::new());
            groups.len() - 1
        });
        groups[index].push(node);
    }
    groups
}

/// A small deterministic generator (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn offset(&mut self, radius: i32) -> i32 {
        self.below((2 * radius + 1) as usize) as i32 - radius
    }
}

/// The state of the search: positions, which nodes count, who sits where.
struct Search<'a> {
    problem: &'a Problem<'a>,
    pos: Vec<Cell>,
    /// The pixel position of each node's cell.
    xy: Vec<(f64, f64)>,
    /// Nodes placed so far (all of the component during annealing).
    active: Vec<bool>,
    occupied: Occupancy,
    /// How many cells a box reaches beyond its own, across and down.
    reach: (i32, i32),
    /// The edges at each node.
    incident: Vec<Vec<usize>>,
    /// Scratch marks of the edges and nodes a move touches.
    edge_mark: Vec<bool>,
    node_mark: Vec<bool>,
    /// Scratch list of the edges a move touches.
    touched: Vec<usize>,
}

impl<'a> Search<'a> {
    fn new(problem: &'a Problem<'a>) -> Search<'a> {
        let n = problem.half.len();
        let mut incident = vec![Vec::new(); n];
        for (e, &(a, b)) in problem.edges.iter().enumerate() {
            incident[a].push(e);
            incident[b].push(e);
        }
        Search {
            problem,
            pos: vec![(0, 0); n],
            xy: vec![(0.0, 0.0); n],
            active: vec![false; n],
            occupied: Occupancy::default(),
            reach: {
                let widest = problem.half.iter().map(|h| h.0).fold(0.0, f64::max);
                let tallest = problem.half.iter().map(|h| h.1).fold(0.0, f64::max);
                (
                    ((widest + CLEARANCE) / problem.cell.0).ceil() as i32,
                    ((tallest + CLEARANCE) / problem.cell.1).ceil() as i32,
                )
            },
            incident,
            edge_mark: vec![false; problem.edges.len()],
            node_mark: vec![false; n],
            touched: Vec::new(),
        }
    }

    fn point(&self, node: usize) -> (f64, f64) {
        self.xy[node]
    }

    /// Puts a node in a cell (the caller keeps `occupied` up to date).
    fn put(&mut self, node: usize, cell: Cell) {
        self.pos[node] = cell;
        self.xy[node] = (
            f64::from(cell.0) * self.problem.cell.0,
            f64::from(cell.1) * self.problem.cell.1,
        );
    }

    fn edge_active(&self, e: usize) -> bool {
        let (a, b) = self.problem.edges[e];
        self.active[a] && self.active[b]
    }

    fn other(&self, e: usize, node: usize) -> usize {
        let (a, b) = self.problem.edges[e];
        if a == node {
            b
        } else {
            a
        }
    }

    fn degree(&self, node: usize) -> usize {
        self.incident[node].len()
    }

    /// Lays one component out; returns the cells in the component's order.
    ///
    /// `STARTS` runs are annealed, from the greedy seed and from the same
    /// seed after stress majorisation (which unfolds the cycles of the
    /// junction structure) with different random numbers, and the cheapest
    /// result is kept.
    fn component(&mut self, nodes: &[usize]) -> Vec<Cell> {
        self.occupied.clear();
        self.seed(nodes);
        let greedy: Vec<Cell> = nodes.iter().map(|&n| self.pos[n]).collect();
        let mut best: Option<(f64, Vec<Cell>)> = None;
        let starts = if nodes.len() <= STRESS_LIMIT {
            STARTS
        } else {
            1
        };
        for start in 0..starts {
            if start >= 1 {
                if nodes.len() < 4 {
                    break;
                }
                let smooth = self.stress(nodes, &greedy);
                self.snap(nodes, &smooth);
            } else {
                self.set(nodes, &greedy);
            }
            self.anneal(nodes, start as u64);
            let cost = self.total(nodes);
            if best.as_ref().is_none_or(|(c, _)| cost < *c - 1e-9) {
                best = Some((cost, nodes.iter().map(|&n| self.pos[n]).collect()));
            }
        }
        if let Some((_, cells)) = best {
            self.set(nodes, &cells);
        }
        self.orient(nodes);
        let cells = nodes.iter().map(|&n| self.pos[n]).collect();
        for &node in nodes {
            self.active[node] = false;
        }
        cells
    }

    /// Puts the nodes of a component in the given cells.
    fn set(&mut self, nodes: &[usize], cells: &[Cell]) {
        for (&n, &cell) in nodes.iter().zip(cells) {
            self.put(n, cell);
        }
        self.occupied.fill(nodes.iter().map(|&n| (self.pos[n], n)));
    }

    /// Stress majorisation from the given cells: node positions (in cells)
    /// whose distances approach the graph distances, turned so that the
    /// bonds lie as close to the axes as they can.
    fn stress(&self, nodes: &[usize], start: &[Cell]) -> Vec<(f64, f64)> {
        let m = nodes.len();
        let local: HashMap<usize, usize> = nodes.iter().enumerate().map(|(i, &n)| (n, i)).collect();
        // Graph distances, breadth first from every node.
        let mut dist = vec![vec![usize::MAX; m]; m];
        for (i, row) in dist.iter_mut().enumerate() {
            row[i] = 0;
            let mut queue = std::collections::VecDeque::from([nodes[i]]);
            while let Some(node) = queue.pop_front() {
                let d = row[local[&node]];
                for &e in &self.incident[node] {
                    let next = local[&self.other(e, node)];
                    if row[next] == usize::MAX {
                        row[next] = d + 1;
                        queue.push_back(self.other(e, node));
                    }
                }
            }
        }
        let mut xy: Vec<(f64, f64)> = start
            .iter()
            .map(|&(x, y)| (f64::from(x), f64::from(y)))
            .collect();
        for _ in 0..300 {
            for i in 0..m {
                let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
                for j in 0..m {
                    if i == j || dist[i][j] == usize::MAX {
                        continue;
                    }
                    let d = dist[i][j] as f64;
                    let w = 1.0 / (d * d);
                    let (dx, dy) = (xy[i].0 - xy[j].0, xy[i].1 - xy[j].1);
                    let r = (dx * dx + dy * dy).sqrt().max(1e-6);
                    sx += w * (xy[j].0 + d * dx / r);
                    sy += w * (xy[j].1 + d * dy / r);
                    sw += w;
                }
                if sw > 0.0 {
                    xy[i] = (sx / sw, sy / sw);
                }
            }
        }
        // The turn that brings the bonds closest to the axes.
        let mut best = (f64::INFINITY, 0.0);
        for step in 0..30 {
            let angle = f64::from(step) * std::f64::consts::FRAC_PI_2 / 30.0;
            let mut misalignment = 0.0;
            for &(a, b) in self.problem.edges {
                if let (Some(&i), Some(&j)) = (local.get(&a), local.get(&b)) {
                    let phi = (xy[j].1 - xy[i].1).atan2(xy[j].0 - xy[i].0) + angle;
                    misalignment += (2.0 * phi).sin().abs();
                }
            }
            if misalignment < best.0 - 1e-9 {
                best = (misalignment, angle);
            }
        }
        let (sin, cos) = best.1.sin_cos();
        xy.iter()
            .map(|&(x, y)| (x * cos - y * sin, x * sin + y * cos))
            .collect()
    }

    /// Puts each node in the free cell nearest its position, the busiest
    /// nodes first.
    fn snap(&mut self, nodes: &[usize], xy: &[(f64, f64)]) {
        let mut order: Vec<usize> = (0..nodes.len()).collect();
        order.sort_by_key(|&i| (std::cmp::Reverse(self.degree(nodes[i])), i));
        self.occupied.clear();
        for i in order {
            let (x, y) = xy[i];
            let mut best: Option<(f64, Cell)> = None;
            let (cx, cy) = (x.round() as i32, y.round() as i32);
            for radius in 0..=nodes.len() as i32 {
                for dy in -radius..=radius {
                    for dx in -radius..=radius {
                        if dx.abs().max(dy.abs()) != radius {
                            continue;
                        }
                        let cell = (cx + dx, cy + dy);
                        if self.occupied.get(cell).is_some() {
                            continue;
                        }
                        let d = (f64::from(cell.0) - x).powi(2) + (f64::from(cell.1) - y).powi(2);
                        if best.is_none_or(|(b, _)| d < b - 1e-12) {
                            best = Some((d, cell));
                        }
                    }
                }
                if best.is_some() {
                    break;
                }
            }
            let cell = best.map_or((cx, cy), |(_, c)| c);
            self.put(nodes[i], cell);
            self.occupied.insert(cell, nodes[i]);
        }
    }

    /// Greedy placement: the junction structure breadth first, then the leaves.
    fn seed(&mut self, nodes: &[usize]) {
        let is_leaf = |s: &Self, n: usize| s.degree(n) <= 1;
        let core: Vec<usize> = nodes
            .iter()
            .copied()
            .filter(|&n| !is_leaf(self, n))
            .collect();
        let mut order: Vec<usize> = Vec::with_capacity(nodes.len());
        let mut seen = vec![false; self.pos.len()];
        let start = core
            .iter()
            .copied()
            .max_by_key(|&n| (self.degree(n), std::cmp::Reverse(n)))
            .unwrap_or(nodes[0]);
        // Breadth first over the core (every core node, even if the core
        // falls apart once the leaves are removed).
        let mut roots = vec![start];
        roots.extend(core.iter().copied());
        for root in roots {
            if seen[root] {
                continue;
            }
            seen[root] = true;
            let mut queue = std::collections::VecDeque::from([root]);
            while let Some(node) = queue.pop_front() {
                order.push(node);
                let mut next: Vec<usize> = self.incident[node]
                    .iter()
                    .map(|&e| self.other(e, node))
                    .filter(|&m| !is_leaf(self, m) && !seen[m])
                    .collect();
                next.sort_by_key(|&m| (std::cmp::Reverse(self.degree(m)), m));
                next.dedup();
                for m in next {
                    if !seen[m] {
                        seen[m] = true;
                        queue.push_back(m);
                    }
                }
            }
        }
        // Then the leaves, in the order of the nodes they hang off.
        let placed_core = order.clone();
        for node in placed_core {
            for &e in &self.incident[node] {
                let leaf = self.other(e, node);
                if !seen[leaf] {
                    seen[leaf] = true;
                    order.push(leaf);
                }
            }
        }
        for &node in nodes {
            if !seen[node] {
                order.push(node);
            }
        }
        let mut last: Option<Cell> = None;
        for node in order {
            let mut anchors: Vec<Cell> = self.incident[node]
                .iter()
                .map(|&e| self.other(e, node))
                .filter(|&m| self.active[m])
                .map(|m| self.pos[m])
                .collect();
            if anchors.is_empty() {
                anchors.push(last.unwrap_or((0, 0)));
            }
            let mut candidates = BTreeSet::new();
            for &(x, y) in &anchors {
                for dy in -2..=2 {
                    for dx in -2..=2 {
                        let cell = (x + dx, y + dy);
                        if self.occupied.get(cell).is_none() {
                            candidates.insert(cell);
                        }
                    }
                }
            }
            self.active[node] = true;
            let mut best: Option<(f64, Cell)> = None;
            for cell in candidates {
                self.put(node, cell);
                let cost = self.partial(&[node]);
                if best.is_none_or(|(c, _)| cost < c - 1e-9) {
                    best = Some((cost, cell));
                }
            }
            let cell = best.map_or((0, 0), |(_, c)| c);
            self.put(node, cell);
            self.occupied.insert(cell, node);
            last = Some(cell);
        }
    }

    /// Simulated annealing from the seed; keeps the best placement seen.
    fn anneal(&mut self, nodes: &[usize], seed: u64) {
        if nodes.len() < 2 {
            return;
        }
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15 ^ (nodes.len() as u64) ^ (seed << 32));
        // A move costs about a check per edge of the graph.
        let n_edges = self.problem.edges.len().max(1);
        let steps = (nodes.len() * STEPS_PER_NODE)
            .max(MIN_STEPS)
            .min(WORK / (STARTS * n_edges));
        let shift_moves = if n_edges <= SHIFT_LIMIT {
            SHIFT_MOVES
        } else {
            0.0
        };
        let mut inside: Vec<usize> = Vec::with_capacity(nodes.len());
        let mut star: Vec<usize> = Vec::new();
        let hubs: Vec<usize> = nodes
            .iter()
            .copied()
            .filter(|&n| self.degree(n) > 1)
            .collect();
        let (t_start, t_end) = (T_START, T_END);
        let mut cost = 0.0;
        let mut best = 0.0;
        let mut best_pos: Vec<Cell> = nodes.iter().map(|&n| self.pos[n]).collect();
        for step in 0..steps {
            let temperature = t_start * (t_end / t_start).powf(step as f64 / steps as f64);
            if rng.unit() < shift_moves {
                // Shift every node beyond a grid line by one cell, towards
                // the line or away from it: a move no single node can make.
                let vertical = rng.unit() < 0.5;
                let coordinate = |c: Cell| if vertical { c.0 } else { c.1 };
                let line = coordinate(self.pos[nodes[rng.below(nodes.len())]]);
                let by = if rng.unit() < 0.5 { -1 } else { 1 };
                inside.clear();
                inside.extend(
                    nodes
                        .iter()
                        .copied()
                        .filter(|&n| coordinate(self.pos[n]) > line),
                );
                let step_of = |c: Cell, by: i32| {
                    if vertical {
                        (c.0 + by, c.1)
                    } else {
                        (c.0, c.1 + by)
                    }
                };
                let blocked = by < 0
                    && inside.iter().any(|&n| {
                        self.occupied
                            .get(step_of(self.pos[n], by))
                            .is_some_and(|m| coordinate(self.pos[m]) <= line)
                    });
                if inside.is_empty() || blocked {
                    continue;
                }
                let before = self.total(nodes);
                for &n in &inside {
                    self.put(n, step_of(self.pos[n], by));
                }
                let delta = self.total(nodes) - before;
                if delta <= 0.0 || rng.unit() < (-delta / temperature).exp() {
                    self.occupied.fill(nodes.iter().map(|&n| (self.pos[n], n)));
                    cost += delta;
                    if cost < best - 1e-9 {
                        best = cost;
                        for (slot, &n) in best_pos.iter_mut().zip(nodes) {
                            *slot = self.pos[n];
                        }
                    }
                } else {
                    for &n in &inside {
                        self.put(n, step_of(self.pos[n], -by));
                    }
                }
                continue;
            }
            if !hubs.is_empty() && rng.unit() < STAR_MOVES {
                // Move a node of the junction structure with the elements
                // hanging off it, into free cells.
                let hub = hubs[rng.below(hubs.len())];
                let by = (rng.offset(2), rng.offset(2));
                if by == (0, 0) {
                    continue;
                }
                star.clear();
                star.push(hub);
                for &e in &self.incident[hub] {
                    let leaf = self.other(e, hub);
                    if self.degree(leaf) == 1 && !star.contains(&leaf) {
                        star.push(leaf);
                    }
                }
                let free = star.iter().all(|&n| {
                    let to = (self.pos[n].0 + by.0, self.pos[n].1 + by.1);
                    self.occupied.get(to).is_none_or(|m| star.contains(&m))
                });
                if !free {
                    continue;
                }
                let before = self.partial(&star);
                self.translate(&star, by);
                let delta = self.partial(&star) - before;
                if delta <= 0.0 || rng.unit() < (-delta / temperature).exp() {
                    cost += delta;
                    if cost < best - 1e-9 {
                        best = cost;
                        for (slot, &n) in best_pos.iter_mut().zip(nodes) {
                            *slot = self.pos[n];
                        }
                    }
                } else {
                    self.translate(&star, (-by.0, -by.1));
                }
                continue;
            }
            let node = nodes[rng.below(nodes.len())];
            let from = self.pos[node];
            let target = if rng.unit() < 0.4 && !self.incident[node].is_empty() {
                let e = self.incident[node][rng.below(self.incident[node].len())];
                let (x, y) = self.pos[self.other(e, node)];
                (x + rng.offset(1), y + rng.offset(1))
            } else {
                let radius = if rng.unit() < 0.7 { 1 } else { 3 };
                (from.0 + rng.offset(radius), from.1 + rng.offset(radius))
            };
            if target == from {
                continue;
            }
            let swap = self.occupied.get(target);
            let pair = [node, swap.unwrap_or(node)];
            let moved = if swap.is_some() {
                &pair[..]
            } else {
                &pair[..1]
            };
            let before = self.partial(moved);
            self.shift(node, target, swap);
            let after = self.partial(moved);
            let delta = after - before;
            if delta <= 0.0 || rng.unit() < (-delta / temperature).exp() {
                cost += delta;
                if cost < best - 1e-9 {
                    best = cost;
                    for (slot, &n) in best_pos.iter_mut().zip(nodes) {
                        *slot = self.pos[n];
                    }
                }
            } else {
                self.shift(node, from, swap);
            }
        }
        for (&n, &cell) in nodes.iter().zip(&best_pos) {
            self.put(n, cell);
        }
        self.occupied.fill(nodes.iter().map(|&n| (self.pos[n], n)));
    }

    /// Moves every node of `group` by `by`, into cells that are free or
    /// left by the group.
    fn translate(&mut self, group: &[usize], by: (i32, i32)) {
        for &n in group {
            self.occupied.remove(self.pos[n]);
        }
        for &n in group {
            let to = (self.pos[n].0 + by.0, self.pos[n].1 + by.1);
            self.put(n, to);
            self.occupied.insert(to, n);
        }
    }

    /// Moves `node` to `target`; the node `swap` sitting there goes to
    /// `node`'s old cell.
    fn shift(&mut self, node: usize, target: Cell, swap: Option<usize>) {
        let from = self.pos[node];
        self.occupied.remove(from);
        if let Some(other) = swap {
            self.put(other, from);
            self.occupied.insert(from, other);
        }
        self.put(node, target);
        self.occupied.insert(target, node);
    }

    /// Turns the component to the best of the grid's eight symmetries.
    fn orient(&mut self, nodes: &[usize]) {
        let original: Vec<Cell> = nodes.iter().map(|&n| self.pos[n]).collect();
        let mut best: Option<((i64, bool, i64, i64), usize)> = None;
        for symmetry in 0..8 {
            for (&n, &cell) in nodes.iter().zip(&original) {
                self.put(n, transform(cell, symmetry));
            }
            let cost = (self.total(nodes) * 1000.0).round() as i64;
            let (mut right, mut down) = (0i64, 0i64);
            let (mut min, mut max) = ((i32::MAX, i32::MAX), (i32::MIN, i32::MIN));
            for &n in nodes {
                let (x, y) = self.pos[n];
                min = (min.0.min(x), min.1.min(y));
                max = (max.0.max(x), max.1.max(y));
            }
            for &(a, b) in self.problem.edges {
                if self.active[a] && self.active[b] {
                    right += i64::from((self.pos[b].0 - self.pos[a].0).signum());
                    down += i64::from((self.pos[b].1 - self.pos[a].1).signum());
                }
            }
            let width = f64::from(max.0 - min.0) * self.problem.cell.0;
            let height = f64::from(max.1 - min.1) * self.problem.cell.1;
            let key = (cost, width < height, -right, -down);
            if best.is_none_or(|(k, _)| key < k) {
                best = Some((key, symmetry));
            }
        }
        let symmetry = best.map_or(0, |(_, s)| s);
        for (&n, &cell) in nodes.iter().zip(&original) {
            self.put(n, transform(cell, symmetry));
        }
    }

    /// The whole cost of the active nodes (used to compare orientations).
    fn total(&mut self, nodes: &[usize]) -> f64 {
        // Summing the partial costs of single nodes counts each term once
        // per node it touches; sum term by term instead.
        let edges: Vec<usize> = (0..self.problem.edges.len())
            .filter(|&e| self.edge_active(e))
            .collect();
        let mut cost = 0.0;
        for (i, &e) in edges.iter().enumerate() {
            cost += self.length_cost(e);
            for &f in &edges[i + 1..] {
                cost += self.cross_cost(e, f);
            }
            for &w in nodes {
                cost += self.through_cost(e, w);
            }
        }
        for &x in nodes {
            let at = &self.incident[x];
            for (i, &e) in at.iter().enumerate() {
                for &f in &at[i + 1..] {
                    cost += self.angle_cost(x, e, f);
                }
            }
        }
        cost
    }

    /// The cost terms that depend on the position of a node of `moved`.
    fn partial(&mut self, moved: &[usize]) -> f64 {
        let mut touched = std::mem::take(&mut self.touched);
        touched.clear();
        for &node in moved {
            self.node_mark[node] = true;
            for &e in &self.incident[node] {
                if !self.edge_mark[e] && self.edge_active(e) {
                    self.edge_mark[e] = true;
                    touched.push(e);
                }
            }
        }
        let n_edges = self.problem.edges.len();
        let mut cost = 0.0;
        for &e in &touched {
            cost += self.length_cost(e);
            for f in 0..n_edges {
                if (self.edge_mark[f] && f <= e) || !self.edge_active(f) {
                    continue;
                }
                cost += self.cross_cost(e, f);
            }
            // Only nodes whose cells lie near the bond's cells can be in its way.
            let (a, b) = self.problem.edges[e];
            let (pa, pb) = (self.pos[a], self.pos[b]);
            for y in pa.1.min(pb.1) - self.reach.1..=pa.1.max(pb.1) + self.reach.1 {
                for x in pa.0.min(pb.0) - self.reach.0..=pa.0.max(pb.0) + self.reach.0 {
                    if let Some(w) = self.occupied.get((x, y)) {
                        cost += self.through_cost(e, w);
                    }
                }
            }
        }
        for &w in moved {
            for f in 0..n_edges {
                if !self.edge_mark[f] && self.edge_active(f) {
                    cost += self.through_cost(f, w);
                }
            }
        }
        // Angles at the moved nodes, and at their neighbours between an
        // edge to a moved node and any other edge.
        for &x in moved {
            let at = &self.incident[x];
            for (i, &e) in at.iter().enumerate() {
                for &f in &at[i + 1..] {
                    cost += self.angle_cost(x, e, f);
                }
            }
        }
        for &e in &touched {
            for x in [self.problem.edges[e].0, self.problem.edges[e].1] {
                if self.node_mark[x] {
                    continue;
                }
                for &f in &self.incident[x] {
                    // Pairs of two touched edges at x are counted once.
                    if f == e || (self.edge_mark[f] && f < e) {
                        continue;
                    }
                    cost += self.angle_cost(x, e, f);
                }
            }
        }
        for &e in &touched {
            self.edge_mark[e] = false;
        }
        for &node in moved {
            self.node_mark[node] = false;
        }
        self.touched = touched;
        cost
    }

    fn length_cost(&self, e: usize) -> f64 {
        let (a, b) = self.problem.edges[e];
        let dx = (self.pos[a].0 - self.pos[b].0).abs();
        let dy = (self.pos[a].1 - self.pos[b].1).abs();
        let mut cost = W_LENGTH * f64::from(dx * dx + dy * dy);
        if dx != 0 && dy != 0 {
            cost += if self.degree(a) > 1 && self.degree(b) > 1 {
                W_SLANT_CORE
            } else {
                W_SLANT
            };
            if dx != dy {
                cost += W_SKEW;
            }
        }
        cost
    }

    fn cross_cost(&self, e: usize, f: usize) -> f64 {
        let (a, b) = self.problem.edges[e];
        let (c, d) = self.problem.edges[f];
        if a == c || a == d || b == c || b == d {
            return 0.0;
        }
        let (pa, pb, pc, pd) = (self.pos[a], self.pos[b], self.pos[c], self.pos[d]);
        if pa.0.max(pb.0) < pc.0.min(pd.0)
            || pc.0.max(pd.0) < pa.0.min(pb.0)
            || pa.1.max(pb.1) < pc.1.min(pd.1)
            || pc.1.max(pd.1) < pa.1.min(pb.1)
        {
            return 0.0;
        }
        let crosses = super::geometry::segments_cross(
            self.point(a).into(),
            self.point(b).into(),
            self.point(c).into(),
            self.point(d).into(),
        );
        if crosses {
            W_CROSS
        } else {
            0.0
        }
    }

    fn through_cost(&self, e: usize, w: usize) -> f64 {
        let (a, b) = self.problem.edges[e];
        if w == a || w == b || !self.active[w] {
            return 0.0;
        }
        let (cx, cy) = self.point(w);
        let (hx, hy) = self.problem.half[w];
        let ((ax, ay), (bx, by)) = (self.point(a), self.point(b));
        // Most boxes are far from the bond: reject by the bounding boxes first.
        if cx + hx + CLEARANCE < ax.min(bx)
            || cx - hx - CLEARANCE > ax.max(bx)
            || cy + hy + CLEARANCE < ay.min(by)
            || cy - hy - CLEARANCE > ay.max(by)
        {
            return 0.0;
        }
        let rect = super::geometry::Rect::around((cx, cy).into(), hx + CLEARANCE, hy + CLEARANCE);
        if rect.hits_segment(self.point(a).into(), self.point(b).into()) {
            W_THROUGH
        } else {
            0.0
        }
    }

    fn angle_cost(&self, x: usize, e: usize, f: usize) -> f64 {
        let (u, v) = (self.other(e, x), self.other(f, x));
        if u == v || !self.active[x] || !self.active[u] || !self.active[v] {
            return 0.0;
        }
        let (px, py) = self.point(x);
        let (ux, uy) = self.point(u);
        let (vx, vy) = self.point(v);
        let (ax, ay, bx, by) = (ux - px, uy - py, vx - px, vy - py);
        // The angle is below MIN_ANGLE when its cosine is above cos(MIN_ANGLE).
        let dot = ax * bx + ay * by;
        let limit = MIN_ANGLE.cos();
        if dot > 0.0 && dot * dot > limit * limit * (ax * ax + ay * ay) * (bx * bx + by * by) {
            W_ANGLE
        } else {
            0.0
        }
    }
}

/// Which node sits in which cell: a dense grid that grows as needed.
#[derive(Debug, Default)]
struct Occupancy {
    origin: Cell,
    width: i32,
    height: i32,
    slots: Vec<usize>,
}

impl Occupancy {
    const EMPTY: usize = usize::MAX;
    /// Room added on every side when the grid grows.
    const MARGIN: i32 = 8;

    fn slot(&self, (x, y): Cell) -> Option<usize> {
        let (dx, dy) = (x - self.origin.0, y - self.origin.1);
        (dx >= 0 && dy >= 0 && dx < self.width && dy < self.height)
            .then(|| (dy * self.width + dx) as usize)
    }

    fn get(&self, cell: Cell) -> Option<usize> {
        self.slot(cell)
            .map(|i| self.slots[i])
            .filter(|&n| n != Self::EMPTY)
    }

    fn insert(&mut self, cell: Cell, node: usize) {
        if self.slot(cell).is_none() {
            self.grow(cell);
        }
        if let Some(i) = self.slot(cell) {
            self.slots[i] = node;
        }
    }

    fn remove(&mut self, cell: Cell) {
        if let Some(i) = self.slot(cell) {
            self.slots[i] = Self::EMPTY;
        }
    }

    fn clear(&mut self) {
        self.slots.fill(Self::EMPTY);
    }

    fn fill(&mut self, cells: impl Iterator<Item = (Cell, usize)>) {
        self.clear();
        for (cell, node) in cells {
            self.insert(cell, node);
        }
    }

    /// Makes room for `cell`, keeping what is stored.
    fn grow(&mut self, cell: Cell) {
        let (x0, y0) = if self.width == 0 {
            cell
        } else {
            (self.origin.0.min(cell.0), self.origin.1.min(cell.1))
        };
        let (x1, y1) = if self.width == 0 {
            cell
        } else {
            (
                (self.origin.0 + self.width - 1).max(cell.0),
                (self.origin.1 + self.height - 1).max(cell.1),
            )
        };
        let origin = (x0 - Self::MARGIN, y0 - Self::MARGIN);
        let (width, height) = (
            x1 - x0 + 1 + 2 * Self::MARGIN,
            y1 - y0 + 1 + 2 * Self::MARGIN,
        );
        let mut slots = vec![Self::EMPTY; (width * height) as usize];
        for dy in 0..self.height {
            for dx in 0..self.width {
                let node = self.slots[(dy * self.width + dx) as usize];
                let (x, y) = (self.origin.0 + dx - origin.0, self.origin.1 + dy - origin.1);
                slots[(y * width + x) as usize] = node;
            }
        }
        *self = Occupancy {
            origin,
            width,
            height,
            slots,
        };
    }
}

/// One of the eight symmetries of the grid.
fn transform((x, y): Cell, symmetry: usize) -> Cell {
    let (x, y) = if symmetry & 4 != 0 { (y, x) } else { (x, y) };
    let x = if symmetry & 1 != 0 { -x } else { x };
    let y = if symmetry & 2 != 0 { -y } else { y };
    (x, y)
}
