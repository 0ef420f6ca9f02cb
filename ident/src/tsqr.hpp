#pragma once
// Internal: R factor of a tall matrix by blocked (tall-skinny) Householder QR. The rows are
// produced block by block by `fill(first_row, rows, out_block)`, so the full matrix is never
// stored; each step factors [R_so_far; next block]. Same backward stability as one Householder
// QR of the whole matrix (Demmel et al., "Communication-optimal parallel and sequential QR",
// 2012), and cache friendly: the blocks stay in L2.
#include <algorithm>

#include <Eigen/Dense>

namespace digitus::ident::detail {

constexpr Eigen::Index kTsqrBlock = 2048;

/// Returns the cols x cols upper-triangular R with R^T R = M^T M for the rows x cols matrix M.
template <class Fill>
Eigen::MatrixXd tsqr_r(Eigen::Index rows, Eigen::Index cols, Fill&& fill) {
  Eigen::MatrixXd buf(kTsqrBlock + cols, cols);
  Eigen::MatrixXd r = Eigen::MatrixXd::Zero(cols, cols);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(kTsqrBlock + cols, cols);
  bool have = false;
  for (Eigen::Index start = 0; start < rows; start += kTsqrBlock) {
    const Eigen::Index n = std::min(kTsqrBlock, rows - start);
    Eigen::Index off = 0;
    if (have) {
      buf.topRows(cols) = r;
      off = cols;
    }
    auto block = buf.middleRows(off, n);
    fill(start, n, block);
    const Eigen::Index m = off + n;
    if (m < cols) {  // fewer rows than columns so far: pad with zeros
      buf.middleRows(m, cols - m).setZero();
    }
    qr.compute(buf.topRows(std::max(m, cols)));
    r = qr.matrixQR().topRows(cols).triangularView<Eigen::Upper>();
    have = true;
  }
  return r;
}

}  // namespace digitus::ident::detail
