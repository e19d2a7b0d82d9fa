// Small singular-value solves: one-sided Jacobi (Hestenes) on the rows of a matrix of up to 6
// rows and DOF columns. Orthogonalising the rows directly, rather than diagonalising J Jᵀ,
// keeps small singular values accurate to rounding of ‖J‖ instead of its square root.

alias Rows = array<array<real, DOF>, 6>;

// The singular values of rows first..first+m of a (each of length n), largest first, in sv[0..m]
// (the rest −1).
fn row_singular_values(a: ptr<function, Rows>, first: u32, m: u32, sv: ptr<function, array<real, 6>>) {
    for (var sweep = 0u; sweep < 10u; sweep++) {
        var rotated = false;
        for (var p = first; p < first + m; p++) {
            for (var q = p + 1u; q < first + m; q++) {
                var alpha = real(0.0);
                var beta = real(0.0);
                var gamma = real(0.0);
                for (var k = 0u; k < DOF; k++) {
                    alpha += (*a)[p][k] * (*a)[p][k];
                    beta += (*a)[q][k] * (*a)[q][k];
                    gamma += (*a)[p][k] * (*a)[q][k];
                }
                if (abs(gamma) <= 1e-6 * sqrt(alpha * beta)) { continue; }
                rotated = true;
                // The rotation that makes rows p and q orthogonal (Golub & Van Loan, 8.6.3).
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = select(real(-1.0), real(1.0), zeta >= 0.0) / (abs(zeta) + sqrt(1.0 + zeta * zeta));
                let c = 1.0 / sqrt(1.0 + t * t);
                let s = c * t;
                for (var k = 0u; k < DOF; k++) {
                    let x = (*a)[p][k];
                    let y = (*a)[q][k];
                    (*a)[p][k] = c * x - s * y;
                    (*a)[q][k] = s * x + c * y;
                }
            }
        }
        if (!rotated) { break; }
    }
    for (var i = 0u; i < m; i++) {
        var norm2 = real(0.0);
        for (var k = 0u; k < DOF; k++) {
            norm2 += (*a)[first + i][k] * (*a)[first + i][k];
        }
        (*sv)[i] = sqrt(norm2);
    }
    // Largest first, by compare-exchange over fixed bounds, the unused entries below every
    // singular value. (A data-dependent insertion sort here came out wrong on llvmpipe's GL
    // driver, though naga's GLSL was right.)
    for (var i = m; i < 6u; i++) { (*sv)[i] = real(-1.0); }
    for (var i = 0u; i < 5u; i++) {
        for (var j = i + 1u; j < 6u; j++) {
            let hi = max((*sv)[i], (*sv)[j]);
            let lo = min((*sv)[i], (*sv)[j]);
            (*sv)[i] = hi;
            (*sv)[j] = lo;
        }
    }
}

// Solves G y = e for a symmetric positive definite 6x6 G by Cholesky (G = L Lᵀ, L in place).
fn cholesky_solve6(g: ptr<function, array<array<real, 6>, 6>>, e: array<real, 6>) -> array<real, 6> {
    for (var j = 0u; j < 6u; j++) {
        var d = (*g)[j][j];
        for (var k = 0u; k < j; k++) { d -= (*g)[j][k] * (*g)[j][k]; }
        let l = sqrt(max(d, real(0.0)));
        (*g)[j][j] = l;
        for (var i = j + 1u; i < 6u; i++) {
            var x = (*g)[i][j];
            for (var k = 0u; k < j; k++) { x -= (*g)[i][k] * (*g)[j][k]; }
            (*g)[i][j] = x / l;
        }
    }
    var y = e;
    for (var i = 0u; i < 6u; i++) {
        for (var k = 0u; k < i; k++) { y[i] -= (*g)[i][k] * y[k]; }
        y[i] /= (*g)[i][i];
    }
    for (var t = 0u; t < 6u; t++) {
        let i = 5u - t;
        for (var k = i + 1u; k < 6u; k++) { y[i] -= (*g)[k][i] * y[k]; }
        y[i] /= (*g)[i][i];
    }
    return y;
}
