//! Simulated annealing of a placement, and its final orientation.

use super::{
    Cell, Rng, Search, ANNEAL_WORK, MIN_STEPS, SHIFT_LIMIT, SHIFT_MOVES, STARTS, STAR_MOVES,
    STEPS_PER_NODE, T_END, T_START, WORK,
};

impl Search<'_> {
    /// Simulated annealing from the seed; keeps the best placement seen.
    pub(super) fn anneal(&mut self, nodes: &[usize], seed: u64) {
        if nodes.len() < 2 {
            return;
        }
        let mut rng = Rng(0x9E37_79B9_7F4A_7C15 ^ (nodes.len() as u64) ^ (seed << 32));
        // A move costs about a check per edge of the graph.
        let n_edges = self.problem.edges.len().max(1);
        // What a move costs grows with the degrees it touches (a hub moved
        // with its elements re-scores all their bonds): a budget of cost
        // terms per start bounds the moves of graphs with busy nodes.
        let max_degree = nodes.iter().map(|&n| self.degree(n)).max().unwrap_or(1);
        let per_move = 2 * n_edges
            + (n_edges as f64 * STAR_MOVES * max_degree as f64) as usize
            + max_degree * max_degree;
        let steps = (nodes.len() * STEPS_PER_NODE)
            .max(MIN_STEPS)
            .min(WORK / (STARTS * n_edges))
            .min(ANNEAL_WORK / per_move.max(1));
        let shift_moves = if n_edges <= SHIFT_LIMIT {
            SHIFT_MOVES
        } else {
            0.0
        };
        let mut scratch = Vec::with_capacity(nodes.len());
        let hubs: Vec<usize> = nodes
            .iter()
            .copied()
            .filter(|&n| self.degree(n) > 1)
            .collect();
        let mut cost = 0.0;
        let mut best = 0.0;
        let mut best_pos: Vec<Cell> = nodes.iter().map(|&n| self.pos[n]).collect();
        let work_start = self.work;
        for step in 0..steps {
            // A safety net: the estimate above is far from binding this.
            if self.work - work_start > 10 * ANNEAL_WORK {
                break;
            }
            let temperature = T_START * (T_END / T_START).powf(step as f64 / steps as f64);
            let mut walk = Walk {
                rng: &mut rng,
                temperature,
                scratch: &mut scratch,
            };
            let accepted = if walk.rng.unit() < shift_moves {
                self.shift_move(nodes, &mut walk)
            } else if !hubs.is_empty() && walk.rng.unit() < STAR_MOVES {
                self.star_move(&hubs, &mut walk)
            } else {
                self.node_move(nodes, &mut walk)
            };
            let Some(delta) = accepted else {
                continue;
            };
            cost += delta;
            if cost < best - 1e-9 {
                best = cost;
                for (slot, &n) in best_pos.iter_mut().zip(nodes) {
                    *slot = self.pos[n];
                }
            }
        }
        for (&n, &cell) in nodes.iter().zip(&best_pos) {
            self.put(n, cell);
        }
        self.occupied.fill(nodes.iter().map(|&n| (self.pos[n], n)));
    }

    /// Shifts every node beyond a grid line by one cell, towards the line
    /// or away from it: a move no single node can make. The change of cost
    /// when the move is made and kept.
    fn shift_move(&mut self, nodes: &[usize], walk: &mut Walk) -> Option<f64> {
        let vertical = walk.rng.unit() < 0.5;
        let coordinate = |c: Cell| if vertical { c.0 } else { c.1 };
        let line = coordinate(self.pos[nodes[walk.rng.below(nodes.len())]]);
        let by = if walk.rng.unit() < 0.5 { -1 } else { 1 };
        let inside = &mut *walk.scratch;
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
            return None;
        }
        let before = self.total(nodes);
        for &n in inside.iter() {
            self.put(n, step_of(self.pos[n], by));
        }
        let delta = self.total(nodes) - before;
        if walk.accepts(delta) {
            self.occupied.fill(nodes.iter().map(|&n| (self.pos[n], n)));
            return Some(delta);
        }
        for &n in walk.scratch.iter() {
            self.put(n, step_of(self.pos[n], -by));
        }
        None
    }

    /// Moves a node of the junction structure with the elements hanging
    /// off it, into free cells. The change of cost when it is kept.
    fn star_move(&mut self, hubs: &[usize], walk: &mut Walk) -> Option<f64> {
        let hub = hubs[walk.rng.below(hubs.len())];
        let by = (walk.rng.offset(2), walk.rng.offset(2));
        if by == (0, 0) {
            return None;
        }
        let star = &mut *walk.scratch;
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
            return None;
        }
        let before = self.partial(star);
        self.translate(star, by);
        let delta = self.partial(star) - before;
        if walk.accepts(delta) {
            return Some(delta);
        }
        self.translate(walk.scratch, (-by.0, -by.1));
        None
    }

    /// Moves one node near a neighbour or near where it is, swapping with
    /// the node there. The change of cost when it is kept.
    fn node_move(&mut self, nodes: &[usize], walk: &mut Walk) -> Option<f64> {
        let rng = &mut *walk.rng;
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
            return None;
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
        let delta = self.partial(moved) - before;
        if walk.accepts(delta) {
            return Some(delta);
        }
        self.shift(node, from, swap);
        None
    }

    /// Moves every node of `group` by `by`, into cells that are free or
    /// left by the group.
    pub(super) fn translate(&mut self, group: &[usize], by: (i32, i32)) {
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
    pub(super) fn shift(&mut self, node: usize, target: Cell, swap: Option<usize>) {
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
    pub(super) fn orient(&mut self, nodes: &[usize]) {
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
}

/// One of the eight symmetries of the grid.
fn transform((x, y): Cell, symmetry: usize) -> Cell {
    let (x, y) = if symmetry & 4 != 0 { (y, x) } else { (x, y) };
    let x = if symmetry & 1 != 0 { -x } else { x };
    let y = if symmetry & 2 != 0 { -y } else { y };
    (x, y)
}

/// One step of the annealing: its random numbers, its temperature, and a
/// list of nodes to reuse.
struct Walk<'w> {
    rng: &'w mut Rng,
    temperature: f64,
    scratch: &'w mut Vec<usize>,
}

impl Walk<'_> {
    /// Metropolis: a move that lowers the cost is kept, one that raises it
    /// by `delta` with probability `exp(-delta/T)`.
    fn accepts(&mut self, delta: f64) -> bool {
        delta <= 0.0 || self.rng.unit() < (-delta / self.temperature).exp()
    }
}
