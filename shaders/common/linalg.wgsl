// Singular values of a 6 x DOF matrix by one-sided Jacobi on its rows. (The IK's 6x6 solve is
// by 3x3 blocks, in shaders/ik.wgsl.)

alias Rows = array<array<real, DOF>, 6>;

// One sweep over all 15 pairs of the 6 rows: five rounds of three disjoint pairs (round-robin
// order), so that neighbouring pairs do not depend on each other and their divisions and square
// roots overlap. As FULL_SWEEP in src/fast/measures.rs.
const FULL_SWEEP = array<vec2<u32>, 15>(
    vec2(0u, 1u), vec2(2u, 3u), vec2(4u, 5u),
    vec2(0u, 2u), vec2(1u, 4u), vec2(3u, 5u),
    vec2(0u, 3u), vec2(1u, 5u), vec2(2u, 4u),
    vec2(0u, 4u), vec2(1u, 3u), vec2(2u, 5u),
    vec2(0u, 5u), vec2(1u, 2u), vec2(3u, 4u),
);

// One sweep within rows 0–2 and within rows 3–5 (the rotational and translational blocks,
// solved side by side). As BLOCK_SWEEP in src/fast/measures.rs.
const BLOCK_SWEEP = array<vec2<u32>, 6>(
    vec2(0u, 1u), vec2(3u, 4u), vec2(0u, 2u), vec2(3u, 5u), vec2(1u, 2u), vec2(4u, 5u),
);

// Rotates rows p and q of a to be orthogonal (Golub & Van Loan, 8.6.3), unless they already are
// to 1e-6; returns whether it rotated. Not rotating is c = 1, s = 0, which leaves the rows
// exactly as they are (no branch, so that the loops around it unroll).
fn rotate_rows(a: ptr<function, Rows>, p: u32, q: u32) -> bool {
    var alpha = real(0.0);
    var beta = real(0.0);
    var gamma = real(0.0);
    for (var k = 0u; k < DOF; k++) {
        alpha += (*a)[p][k] * (*a)[p][k];
        beta += (*a)[q][k] * (*a)[q][k];
        gamma += (*a)[p][k] * (*a)[q][k];
    }
    let rotate = abs(gamma) > 1e-6 * sqrt(alpha * beta);
    // Where it does not rotate, γ may be 0: the quotients are discarded by the selects.
    let zeta = (beta - alpha) / (2.0 * gamma);
    let t = select(real(-1.0), real(1.0), zeta >= 0.0) / (abs(zeta) + sqrt(1.0 + zeta * zeta));
    let c0 = 1.0 / sqrt(1.0 + t * t);
    let c = select(real(1.0), c0, rotate);
    let s = select(real(0.0), c0 * t, rotate);
    for (var k = 0u; k < DOF; k++) {
        let x = (*a)[p][k];
        let y = (*a)[q][k];
        (*a)[p][k] = c * x - s * y;
        (*a)[q][k] = s * x + c * y;
    }
    return rotate;
}

// One-sided Jacobi (Hestenes) on the rows of a matrix of 6 rows and DOF columns: all 6 rows
// together, or (blocks) rows 0–2 and rows 3–5 each on their own, until no pair rotates (at most
// 10 sweeps). The rows' norms are then the singular values. Orthogonalising the rows directly,
// rather than diagonalising J Jᵀ, keeps small singular values accurate to rounding of ‖J‖
// instead of its square root. A block that has converged is left exactly as it is by the other
// block's further sweeps. The CPU twin is orthogonalise_rows in src/fast/measures.rs.
fn orthogonalise_rows(a: ptr<function, Rows>, blocks: bool) {
    for (var sweep = 0u; sweep < 10u; sweep++) {
        var rotated = false;
        if (blocks) {
            for (var k = 0u; k < 6u; k++) {
                let r = rotate_rows(a, BLOCK_SWEEP[k].x, BLOCK_SWEEP[k].y);
                rotated = rotated || r;
            }
        } else {
            for (var k = 0u; k < 15u; k++) {
                let r = rotate_rows(a, FULL_SWEEP[k].x, FULL_SWEEP[k].y);
                rotated = rotated || r;
            }
        }
        if (!rotated) { break; }
    }
}

// The norms of rows first..first+m of a (after orthogonalise_rows, singular values), largest
// first, in the first m entries (the rest −1).
fn largest_row_norms(a: ptr<function, Rows>, first: u32, m: u32) -> array<real, 6> {
    var sv: array<real, 6>;
    for (var i = 0u; i < 6u; i++) {
        var norm2 = real(0.0);
        for (var k = 0u; k < DOF; k++) {
            norm2 += (*a)[i][k] * (*a)[i][k];
        }
        sv[i] = select(real(-1.0), sqrt(norm2), i >= first && i < first + m);
    }
    // Largest first, by compare-exchange over fixed bounds, the unused entries below every
    // singular value. (A data-dependent insertion sort here came out wrong on llvmpipe's GL
    // driver, though naga's GLSL was right.)
    for (var i = 0u; i < 5u; i++) {
        for (var j = i + 1u; j < 6u; j++) {
            let hi = max(sv[i], sv[j]);
            let lo = min(sv[i], sv[j]);
            sv[i] = hi;
            sv[j] = lo;
        }
    }
    return sv;
}
