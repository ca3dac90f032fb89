"""Hand-orientation classifiers (thesis 3.2.2) following the scikit-learn estimator contract.

* :class:`OrientationSVM` -- RBF SVM, one-vs-one (libsvm via scikit-learn), optionally after PCA
  keeping 95 % of the variance. ``fit`` compiles the trained machine into numpy arrays, so
  ``predict`` is one kernel product and one vote product (the decisions of
  ``SVC(break_ties=True)``, at a fraction of its per-call overhead).
* :class:`OrientationBayes` -- Bayesian inference with a histogram (or Gaussian) sensor model
  P(z_k | s_i) per input and the recursive update (3.1) over frames, optionally after PCA.

Metrics: exact and within-1 accuracy on the circular ring of 17 marks.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.decomposition import PCA
from sklearn.model_selection import GridSearchCV, GroupKFold
from sklearn.svm import SVC
from sklearn.utils.multiclass import check_classification_targets
from sklearn.utils.validation import check_is_fitted, validate_data

from pcrc_nodes.core.grip.sensor import N_POSITIONS

__all__ = [
    "OrientationBayes",
    "OrientationSVM",
    "circular_distance",
    "exact_accuracy",
    "select_svm",
    "within1_accuracy",
]

F64 = NDArray[np.float64]


def circular_distance(a: ArrayLike, b: ArrayLike, n: int = N_POSITIONS) -> NDArray[np.int64]:
    """Steps between marks ``a`` and ``b`` on a ring of ``n`` (17 touches 16 and 1)."""
    d = np.abs(np.asarray(a, dtype=np.int64) - np.asarray(b, dtype=np.int64)) % n
    out: NDArray[np.int64] = np.minimum(d, n - d)
    return out


def exact_accuracy(y_true: ArrayLike, y_pred: ArrayLike) -> float:
    """Fraction of exactly right marks."""
    return float(np.mean(np.asarray(y_true) == np.asarray(y_pred)))


def within1_accuracy(y_true: ArrayLike, y_pred: ArrayLike, n: int = N_POSITIONS) -> float:
    """Fraction of marks right or one off, around the ring."""
    return float(np.mean(circular_distance(y_true, y_pred, n) <= 1))


class _Projected(ClassifierMixin, BaseEstimator):  # type: ignore[misc]  # sklearn: no stubs
    """Shared: validation, label encoding and the optional PCA projection."""

    pca: bool
    variance: float
    #: PCA mean and projection (inputs x components); None without PCA
    mean_: F64 | None
    projection_: F64 | None

    def _fit_input(self, X: ArrayLike, y: ArrayLike) -> tuple[F64, NDArray[np.intp]]:
        Xv, yv = validate_data(self, X, y, dtype=np.float64)
        check_classification_targets(yv)
        self.classes_, codes = np.unique(yv, return_inverse=True)
        if self.pca:
            self.pca_ = PCA(n_components=self.variance, svd_solver="full").fit(Xv)
            self.mean_ = self.pca_.mean_
            self.projection_ = np.ascontiguousarray(self.pca_.components_.T)
            Xv = (Xv - self.mean_) @ self.projection_
        else:
            self.pca_ = None
            self.mean_ = None
            self.projection_ = None
        self.n_components_ = int(Xv.shape[1])
        return np.asarray(Xv, dtype=np.float64), codes

    def _project(self, X: ArrayLike, check: bool = True) -> F64:
        check_is_fitted(self, "classes_")
        if check:
            X = validate_data(self, X, dtype=np.float64, reset=False)
        Xv = np.asarray(X, dtype=np.float64)
        if self.projection_ is not None and self.mean_ is not None:
            Xv = (Xv - self.mean_) @ self.projection_
        return np.asarray(Xv, dtype=np.float64)


class OrientationSVM(_Projected):
    """RBF SVM, one-vs-one, optionally after PCA (``variance`` kept); lean compiled predict."""

    def __init__(
        self,
        C: float = 10.0,
        gamma_scale: float = 1.0,
        pca: bool = False,
        variance: float = 0.95,
        tol: float = 1e-3,
    ) -> None:
        self.C = C
        self.gamma_scale = gamma_scale
        self.pca = pca
        self.variance = variance
        self.tol = tol

    def fit(self, X: ArrayLike, y: ArrayLike) -> OrientationSVM:
        """Fit PCA (optional) and the SVM; compile the dense predict arrays."""
        Z, codes = self._fit_input(X, y)
        if self.classes_.size == 1:
            self.svc_ = None
            self.n_support_vectors_ = 0
            return self
        # gamma as a multiple of scikit-learn's "scale": 1 / (n_features var(Z)).
        gamma = self.gamma_scale / (Z.shape[1] * max(float(Z.var()), 1e-12))
        svc = SVC(C=self.C, gamma=gamma, kernel="rbf", tol=self.tol, cache_size=500)
        svc.fit(Z, codes)
        self.svc_ = svc
        self.gamma_ = float(svc._gamma)
        sv = np.asarray(svc.support_vectors_, dtype=np.float64)
        self.support_vectors_ = sv
        self.sv_sq_ = np.einsum("ij,ij->i", sv, sv)
        self.n_support_vectors_ = int(sv.shape[0])
        n_class = self.classes_.size
        # libsvm's one-vs-one layout: pair (i, j), i < j, decision > 0 votes for i.
        starts = np.concatenate([[0], np.cumsum(svc.n_support_)])
        dual = np.asarray(svc._dual_coef_, dtype=np.float64)  # libsvm signs (binary unflipped)
        pairs = [(i, j) for i in range(n_class) for j in range(i + 1, n_class)]
        W = np.zeros((sv.shape[0], len(pairs)))
        vote_i = np.zeros((len(pairs), n_class))
        vote_j = np.zeros((len(pairs), n_class))
        for p, (i, j) in enumerate(pairs):
            si, sj = slice(starts[i], starts[i + 1]), slice(starts[j], starts[j + 1])
            W[si, p] = dual[j - 1, si]
            W[sj, p] = dual[i, sj]
            vote_i[p, i] = 1.0
            vote_j[p, j] = 1.0
        self.weights_ = W
        self.dual_coef_ = np.ascontiguousarray(dual)
        self.sv_starts_ = starts[:-1].astype(np.intp)
        self.pair_i_ = np.array([i for i, _ in pairs], dtype=np.intp)
        self.pair_j_ = np.array([j for _, j in pairs], dtype=np.intp)
        self.intercept_ = np.asarray(svc._intercept_, dtype=np.float64)
        self.vote_i_ = vote_i
        self.vote_j_ = vote_j
        return self

    def decision_function(self, X: ArrayLike) -> F64:
        """Per-class scores (n, n_classes): one-vs-one votes plus a bounded confidence, as
        ``SVC``'s "ovr" shape; with two classes (n,), > 0 favouring ``classes_[1]``."""
        Z = self._project(X)
        if self.classes_.size == 1:
            return np.zeros(Z.shape[0])
        dec = self._decision(Z)
        return -dec.ravel() if self.classes_.size == 2 else self._scores(dec)

    def decision_ovo(self, X: ArrayLike) -> F64:
        """One-vs-one decision values (n, n_pairs), libsvm's pair order (> 0 favours the
        pair's first class)."""
        return self._decision(self._project(X))

    def _decision(self, Z: F64) -> F64:
        d2 = (np.einsum("ij,ij->i", Z, Z)[:, None] + self.sv_sq_[None, :]) - 2.0 * (
            Z @ self.support_vectors_.T
        )
        K = np.exp(-self.gamma_ * np.maximum(d2, 0.0))
        return np.asarray(K @ self.weights_ + self.intercept_, dtype=np.float64)

    def _decision_one(self, z: F64) -> F64:
        # Each support vector weighs only the pairs of its own class: sum the kernel row per
        # class instead of multiplying by the dense (n_sv x n_pairs) matrix.
        d2 = self.sv_sq_ - 2.0 * (self.support_vectors_ @ z) + z @ z
        K = np.exp(-self.gamma_ * np.maximum(d2, 0.0))
        S = np.add.reduceat(self.dual_coef_ * K, self.sv_starts_, axis=1)
        i, j = self.pair_i_, self.pair_j_
        return np.asarray((S[j - 1, i] + S[i, j] + self.intercept_)[None, :], dtype=np.float64)

    def _scores(self, dec: F64) -> F64:
        """Votes + confidence / (3 (|confidence| + 1)), as scikit-learn's ovr transform."""
        win = dec > 0
        votes = win @ self.vote_i_ + (~win) @ self.vote_j_
        conf = dec @ self.vote_i_ - dec @ self.vote_j_
        return np.asarray(votes + conf / (3.0 * (np.abs(conf) + 1.0)), dtype=np.float64)

    def predict(self, X: ArrayLike) -> NDArray[Any]:
        """The mark of each frame: most one-vs-one votes, ties broken by confidence (as
        ``SVC(break_ties=True)``)."""
        Z = self._project(X)
        if self.classes_.size == 1:
            return np.repeat(self.classes_, Z.shape[0])
        return np.asarray(self.classes_[np.argmax(self._scores(self._decision(Z)), axis=1)])

    def predict_fast(self, X: F64) -> NDArray[Any]:
        """``predict`` without input validation, for a trusted float64 (n, n_features) array;
        a single frame takes a sparse path that skips the dense pair matrix."""
        Z = self._project(X, check=False)
        dec = self._decision_one(Z[0]) if Z.shape[0] == 1 else self._decision(Z)
        return np.asarray(self.classes_[np.argmax(self._scores(dec), axis=1)])

    def predict_proba(self, X: ArrayLike) -> F64:
        """Softmax of the per-class scores: a ranking with a probability's shape (not Platt
        calibrated, which would cost five extra fits), as the orientation node publishes."""
        Z = self._project(X)
        if self.classes_.size == 1:
            return np.ones((Z.shape[0], 1))
        s = self._scores(self._decision(Z))
        p = np.exp(s - s.max(axis=1, keepdims=True))
        return np.asarray(p / p.sum(axis=1, keepdims=True), dtype=np.float64)


class OrientationBayes(_Projected):
    """Bayesian inference over the marks with a sensor model P(z_k | s_i) per input (3.1).

    ``likelihood="histogram"`` (default) learns P(z_k | s_i) as a smoothed histogram of each
    input per mark (``bins`` equal bins over the training range, Laplace ``alpha``), the
    discrete sensor model of the thesis; ``"gaussian"`` fits a mean and variance instead.
    ``predict`` classifies each frame from a uniform prior; ``predict_sequence`` and ``update``
    carry the state vector phi from frame to frame, phi_t = phi_{t-1} prod_k P(z_k|s_i) / N,
    with a floor so the filter can still follow a hand that moves.
    """

    def __init__(
        self,
        pca: bool = False,
        variance: float = 0.95,
        likelihood: str = "histogram",
        bins: int = 32,
        alpha: float = 1.0,
        floor: float = 1e-4,
    ) -> None:
        self.pca = pca
        self.variance = variance
        self.likelihood = likelihood
        self.bins = bins
        self.alpha = alpha
        self.floor = floor

    def fit(self, X: ArrayLike, y: ArrayLike) -> OrientationBayes:
        """Learn P(z_k | s_i) for every input k and mark i."""
        if self.likelihood not in ("histogram", "gaussian"):
            raise ValueError(f"likelihood={self.likelihood!r}: expected 'histogram' or 'gaussian'")
        Z, codes = self._fit_input(X, y)
        n_class = self.classes_.size
        if self.likelihood == "gaussian":
            mu = np.zeros((n_class, Z.shape[1]))
            var = np.zeros((n_class, Z.shape[1]))
            for c in range(n_class):
                rows = Z[codes == c]
                mu[c] = rows.mean(axis=0)
                var[c] = rows.var(axis=0)
            var += max(1e-9, float(np.var(Z, axis=0).mean()) * 1e-3)
            inv = 1.0 / var
            self.inv_var_t_ = np.ascontiguousarray(inv.T)
            self.mu_inv_t_ = np.ascontiguousarray((mu * inv).T)
            self.log_const_ = -0.5 * np.sum(mu * mu * inv + np.log(2 * np.pi * var), axis=1)
            return self
        lo = Z.min(axis=0)
        width = np.maximum(Z.max(axis=0) - lo, 1e-9) / self.bins
        self.lo_, self.width_ = lo, width
        b = self._bin(Z)
        k = np.arange(Z.shape[1])
        counts = np.zeros((Z.shape[1], self.bins, n_class))
        for c in range(n_class):
            np.add.at(
                counts[:, :, c], (np.broadcast_to(k, b[codes == c].shape), b[codes == c]), 1.0
            )
        counts += self.alpha
        self.log_table_ = np.log(counts / counts.sum(axis=1, keepdims=True))
        return self

    def _bin(self, Z: F64) -> NDArray[np.intp]:
        b: NDArray[np.intp] = np.clip(
            ((Z - self.lo_) / self.width_).astype(np.intp), 0, self.bins - 1
        )
        return b

    def log_likelihood(self, X: ArrayLike) -> F64:
        """log prod_k P(z_k | s_i) for each frame (n, n_class)."""
        return self._loglik(self._project(X))

    def _loglik(self, Z: F64) -> F64:
        if self.likelihood == "gaussian":
            return np.asarray(
                -0.5 * ((Z * Z) @ self.inv_var_t_) + Z @ self.mu_inv_t_ + self.log_const_,
                dtype=np.float64,
            )
        k = np.arange(Z.shape[1])
        return np.asarray(self.log_table_[k, self._bin(Z)].sum(axis=1), dtype=np.float64)

    def predict_proba(self, X: ArrayLike) -> F64:
        """Posterior of each frame from a uniform prior."""
        return _normalise(self._loglik(self._project(X)))

    def predict(self, X: ArrayLike) -> NDArray[Any]:
        """The most probable mark of each frame, from a uniform prior."""
        ll = self.log_likelihood(X)
        return np.asarray(self.classes_[np.argmax(ll, axis=1)])

    def prior(self) -> F64:
        """The uniform state vector phi_0."""
        check_is_fitted(self, "classes_")
        return np.full(self.classes_.size, 1.0 / self.classes_.size)

    def update(self, phi: F64, x: F64) -> F64:
        """One step of (3.1) for a single trusted frame ``x`` (n_features,): the new phi."""
        z = self._project(x[None, :], check=False)
        return self._step(phi, self._loglik(z)[0])

    def _step(self, phi: F64, ll: F64) -> F64:
        post = np.log(phi) + ll
        post = np.exp(post - post.max())
        post /= post.sum()
        post = np.maximum(post, self.floor)
        return np.asarray(post / post.sum(), dtype=np.float64)

    def predict_sequence(self, X: ArrayLike, groups: ArrayLike | None = None) -> NDArray[Any]:
        """Recursive estimate at every frame of a sequence; phi restarts when ``groups`` changes."""
        Z = self._project(X)
        ll = self._loglik(Z)
        g = np.zeros(len(Z), dtype=np.int64) if groups is None else np.asarray(groups)
        out = np.empty(len(Z), dtype=np.intp)
        phi = self.prior()
        for t in range(len(Z)):
            if t and g[t] != g[t - 1]:
                phi = self.prior()
            phi = self._step(phi, ll[t])
            out[t] = int(np.argmax(phi))
        return np.asarray(self.classes_[out])


def _normalise(ll: F64) -> F64:
    p = np.exp(ll - ll.max(axis=1, keepdims=True))
    return np.asarray(p / p.sum(axis=1, keepdims=True), dtype=np.float64)


def select_svm(
    X: ArrayLike,
    y: ArrayLike,
    groups: ArrayLike,
    pca: bool = False,
    C_grid: tuple[float, ...] = (3.0, 30.0),
    gamma_scale: tuple[float, ...] = (0.25, 1.0),
    n_splits: int = 3,
    n_jobs: int | None = 2,
) -> tuple[OrientationSVM, dict[str, Any]]:
    """Pick C and gamma by grouped cross-validation on the training data only, then refit.

    ``groups`` keeps each grasp (or subject) within one fold, so frames of a grasp never sit on
    both sides. gamma is searched as multiples of scikit-learn's "scale" value.
    """
    Xa = np.asarray(X, dtype=np.float64)
    grid = {"C": list(C_grid), "gamma_scale": list(gamma_scale)}
    n_groups = int(np.unique(np.asarray(groups)).size)
    search = GridSearchCV(
        OrientationSVM(pca=pca),
        grid,
        cv=GroupKFold(n_splits=min(n_splits, n_groups)),
        n_jobs=n_jobs,
        refit=True,
    )
    search.fit(Xa, y, groups=groups)
    best: OrientationSVM = search.best_estimator_
    return best, dict(search.best_params_) | {"cv_score": float(search.best_score_)}
