#include "tidepile/body/dop853.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "tidepile/core/error.hpp"

namespace tidepile::body {

namespace {

// Tableau of DOP853 (Hairer's dop853.f, Hairer, Nørsett & Wanner 1993): 12 stages of the
// 8th-order step, stage 13 = f(t+h, y_new) (first-same-as-last), stages 14–16 for the dense
// output. Verified by the order-of-convergence tests in tests/body.
constexpr int n_stages = 12;
constexpr int n_extended = 16;

constexpr std::array<double, n_extended> c = {0.0,
                                              0.526001519587677318785587544488e-01,
                                              0.789002279381515978178381316732e-01,
                                              0.118350341907227396726757197510,
                                              0.281649658092772603273242802490,
                                              0.333333333333333333333333333333,
                                              0.25,
                                              0.307692307692307692307692307692,
                                              0.651282051282051282051282051282,
                                              0.6,
                                              0.857142857142857142857142857142,
                                              1.0,
                                              1.0,
                                              0.1,
                                              0.2,
                                              0.777777777777777777777777777778};

using Row = std::array<double, n_extended>;
constexpr std::array<Row, n_extended> a = {{
    {},
    {5.26001519587677318785587544488e-2},
    {1.97250569845378994544595329183e-2, 5.91751709536136983633785987549e-2},
    {2.95875854768068491816892993775e-2, 0.0, 8.87627564304205475450678981324e-2},
    {2.41365134159266685502369798665e-1, 0.0, -8.84549479328286085344864962717e-1, 9.24834003261792003115737966543e-1},
    {3.7037037037037037037037037037e-2, 0.0, 0.0, 1.70828608729473871279604482173e-1,
     1.25467687566822425016691814123e-1},
    {3.7109375e-2, 0.0, 0.0, 1.70252211019544039314978060272e-1, 6.02165389804559606850219397283e-2, -1.7578125e-2},
    {3.70920001185047927108779319836e-2, 0.0, 0.0, 1.70383925712239993810214054705e-1,
     1.07262030446373284651809199168e-1, -1.53194377486244017527936158236e-2, 8.27378916381402288758473766002e-3},
    {6.24110958716075717114429577812e-1, 0.0, 0.0, -3.36089262944694129406857109825,
     -8.68219346841726006818189891453e-1, 2.75920996994467083049415600797e1, 2.01540675504778934086186788979e1,
     -4.34898841810699588477366255144e1},
    {4.77662536438264365890433908527e-1, 0.0, 0.0, -2.48811461997166764192642586468,
     -5.90290826836842996371446475743e-1, 2.12300514481811942347288949897e1, 1.52792336328824235832596922938e1,
     -3.32882109689848629194453265587e1, -2.03312017085086261358222928593e-2},
    {-9.3714243008598732571704021658e-1, 0.0, 0.0, 5.18637242884406370830023853209, 1.09143734899672957818500254654,
     -8.14978701074692612513997267357, -1.85200656599969598641566180701e1, 2.27394870993505042818970056734e1,
     2.49360555267965238987089396762, -3.0467644718982195003823669022},
    {2.27331014751653820792359768449, 0.0, 0.0, -1.05344954667372501984066689879e1, -2.00087205822486249909675718444,
     -1.79589318631187989172765950534e1, 2.79488845294199600508499808837e1, -2.85899827713502369474065508674,
     -8.87285693353062954433549289258, 1.23605671757943030647266201528e1, 6.43392746015763530355970484046e-1},
    // Row 12: the weights b of the 8th-order solution.
    {5.42937341165687622380535766363e-2, 0.0, 0.0, 0.0, 0.0, 4.45031289275240888144113950566,
     1.89151789931450038304281599044, -5.8012039600105847814672114227, 3.1116436695781989440891606237e-1,
     -1.52160949662516078556178806805e-1, 2.01365400804030348374776537501e-1, 4.47106157277725905176885569043e-2},
    {5.61675022830479523392909219681e-2, 0.0, 0.0, 0.0, 0.0, 0.0, 2.53500210216624811088794765333e-1,
     -2.46239037470802489917441475441e-1, -1.24191423263816360469010140626e-1, 1.5329179827876569731206322685e-1,
     8.20105229563468988491666602057e-3, 7.56789766054569976138603589584e-3, -8.298e-3},
    {3.18346481635021405060768473261e-2, 0.0, 0.0, 0.0, 0.0, 2.83009096723667755288322961402e-2,
     5.35419883074385676223797384372e-2, -5.49237485713909884646569340306e-2, 0.0, 0.0,
     -1.08347328697249322858509316994e-4, 3.82571090835658412954920192323e-4, -3.40465008687404560802977114492e-4,
     1.41312443674632500278074618366e-1},
    {-4.28896301583791923408573538692e-1, 0.0, 0.0, 0.0, 0.0, -4.69762141536116384314449447206,
     7.68342119606259904184240953878, 4.06898981839711007970213554331, 3.56727187455281109270669543021e-1, 0.0, 0.0,
     0.0, -1.39902416515901462129418009734e-3, 2.9475147891527723389556272149, -9.15095847217987001081870187138},
}};

// Embedded error estimators: the 5th-order one (e5) and the 3rd-order one (b − bhh, e3).
constexpr std::array<double, n_stages> e5 = {0.1312004499419488073250102996e-1,
                                             0.0,
                                             0.0,
                                             0.0,
                                             0.0,
                                             -0.1225156446376204440720569753e1,
                                             -0.4957589496572501915214079952,
                                             0.1664377182454986536961530415e1,
                                             -0.3503288487499736816886487290,
                                             0.3341791187130174790297318841,
                                             0.8192320648511571246570742613e-1,
                                             -0.2235530786388629525884427845e-1};
constexpr double bhh1 = 0.244094488188976377952755905512;
constexpr double bhh2 = 0.733846688281611857341361741547;
constexpr double bhh3 = 0.220588235294117647058823529412e-1;

// Dense output: F₃..F₆ = h Σ_s d[k][s] K_s.
constexpr std::array<Row, 4> d = {{
    {-0.84289382761090128651353491142e1, 0.0, 0.0, 0.0, 0.0, 0.56671495351937776962531783590,
     -0.30689499459498916912797304727e1, 0.23846676565120698287728149680e1, 0.21170345824450282767155149946e1,
     -0.87139158377797299206789907490, 0.22404374302607882758541771650e1, 0.63157877876946881815570249290,
     -0.88990336451333310820698117400e-1, 0.18148505520854727256656404962e2, -0.91946323924783554000451984436e1,
     -0.44360363875948939664310572000e1},
    {0.10427508642579134603413151009e2, 0.0, 0.0, 0.0, 0.0, 0.24228349177525818288430175319e3,
     0.16520045171727028198505394887e3, -0.37454675472269020279518312152e3, -0.22113666853125306036270938578e2,
     0.77334326684722638389603898808e1, -0.30674084731089398182061213626e2, -0.93321305264302278729567221706e1,
     0.15697238121770843886131091075e2, -0.31139403219565177677282850411e2, -0.93529243588444783865713862664e1,
     0.35816841486394083752465898540e2},
    {0.19985053242002433820987653617e2, 0.0, 0.0, 0.0, 0.0, -0.38703730874935176555105901742e3,
     -0.18917813819516756882830838328e3, 0.52780815920542364900561016686e3, -0.11573902539959630126141871134e2,
     0.68812326946963000169666922661e1, -0.10006050966910838403183860980e1, 0.77771377980534432092869265740,
     -0.27782057523535084065932004339e1, -0.60196695231264120758267380846e2, 0.84320405506677161018159903784e2,
     0.11992291136182789328035130030e2},
    {-0.25693933462703749003312586129e2, 0.0, 0.0, 0.0, 0.0, -0.15418974869023643374053993627e3,
     -0.23152937917604549567536039109e3, 0.35763911791061412378285349910e3, 0.93405324183624310003907691704e2,
     -0.37458323136451633156875139351e2, 0.10409964950896230045147246184e3, 0.29840293426660503123344363579e2,
     -0.43533456590011143754432175058e2, 0.96324553959188282948394950600e2, -0.39177261675615439165231486172e2,
     -0.14972683625798562581422125276e3},
}};

using Stages = std::array<VecX, n_extended>;

/// Stages 1..count (K[0] given) of the tableau from (t, y) with step h.
void compute_stages(const OdeRhs& f, double t, const VecX& y, double h, Stages& K, int from, int to) {
  for (int s = from; s < to; ++s) {
    VecX acc = VecX::Zero(y.size());
    for (int j = 0; j < s; ++j)
      if (a[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)] != 0.0)
        acc += a[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)] * K[static_cast<std::size_t>(j)];
    K[static_cast<std::size_t>(s)] = f(t + c[static_cast<std::size_t>(s)] * h, y + h * acc);
  }
}

VecX combine(const Stages& K, const double* weights, int count) {
  VecX acc = VecX::Zero(K[0].size());
  for (int j = 0; j < count; ++j)
    if (weights[j] != 0.0) acc += weights[j] * K[static_cast<std::size_t>(j)];
  return acc;
}

/// Hairer's error norm of DOP853: |h| ‖e5‖² / sqrt((‖e5‖² + 0.01‖e3‖²) n), components scaled.
double error_norm(const Stages& K, double h, const VecX& scale) {
  std::array<double, n_stages> e3{};
  for (int j = 0; j < n_stages; ++j) e3[static_cast<std::size_t>(j)] = a[12][static_cast<std::size_t>(j)];
  e3[0] -= bhh1;
  e3[8] -= bhh2;
  e3[11] -= bhh3;
  const VecX err5 = combine(K, e5.data(), n_stages).cwiseQuotient(scale);
  const VecX err3 = combine(K, e3.data(), n_stages).cwiseQuotient(scale);
  const double n5 = err5.squaredNorm(), n3 = err3.squaredNorm();
  if (n5 == 0.0 && n3 == 0.0) return 0.0;
  return std::abs(h) * n5 / std::sqrt((n5 + 0.01 * n3) * static_cast<double>(scale.size()));
}

/// The 8th-order solution and its continuous extension, K[12] = f(t+h, y_new) filled in.
DenseStep finish_step(const OdeRhs& f, double t, const VecX& y, double h, Stages& K, bool dense) {
  DenseStep step;
  step.t_old = t;
  step.t_new = t + h;
  step.y_old = y;
  step.y_new = y + h * combine(K, a[12].data(), n_stages);
  K[12] = f(t + h, step.y_new);
  if (!dense) return step;
  compute_stages(f, t, y, h, K, 13, n_extended);
  const VecX delta = step.y_new - y;
  step.coefficients.resize(y.size(), 7);
  step.coefficients.col(0) = delta;
  step.coefficients.col(1) = h * K[0] - delta;
  step.coefficients.col(2) = 2.0 * delta - h * (K[12] + K[0]);
  for (int k = 0; k < 4; ++k)
    step.coefficients.col(3 + k) = h * combine(K, d[static_cast<std::size_t>(k)].data(), n_extended);
  return step;
}

double initial_step(const OdeRhs& f, double t0, const VecX& y0, const VecX& f0, double direction,
                    const ErrorScale& scale) {
  // Hairer, Nørsett & Wanner, §II.4 (the starting step of dop853.f).
  const VecX sc = scale(y0, y0);
  const double d0 = y0.cwiseQuotient(sc).norm(), d1 = f0.cwiseQuotient(sc).norm();
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  const VecX f1 = f(t0 + direction * h0, y0 + direction * h0 * f0);
  const double d2 = (f1 - f0).cwiseQuotient(sc).norm() / h0;
  const double h1 =
      std::max(d1, d2) <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / std::max(d1, d2), 1.0 / 8.0);
  return std::min(100.0 * h0, h1);
}

}  // namespace

VecX DenseStep::at(double t) const {
  // y(t_old + x h) = y_old + x(F₀ + (1−x)(F₁ + x(F₂ + (1−x)(F₃ + x(F₄ + (1−x)(F₅ + x F₆)))))).
  const double x = (t - t_old) / (t_new - t_old);
  VecX acc = coefficients.col(6);
  for (int k = 5; k >= 0; --k) acc = coefficients.col(k) + ((k % 2 == 1) ? x : 1.0 - x) * acc;
  return y_old + x * acc;
}

Dop853Step dop853_single_step(const OdeRhs& f, double t, const VecX& y, double h) {
  Stages K;
  K[0] = f(t, y);
  compute_stages(f, t, y, h, K, 1, n_stages);
  DenseStep dense = finish_step(f, t, y, h, K, true);
  return {dense.y_new, std::move(dense)};
}

VecX dop853_integrate(const OdeRhs& f, double t0, const VecX& y0, double t1, const Dop853Options& opt,
                      const StepObserver& observe, Dop853Stats* stats) {
  Dop853Stats st;
  const double direction = t1 >= t0 ? 1.0 : -1.0;
  VecX y = y0;
  double t = t0;
  Stages K;
  K[0] = f(t, y);
  st.evaluations = 1;
  double h = opt.initial_step_s > 0 ? opt.initial_step_s : initial_step(f, t0, y0, K[0], direction, opt.scale);
  if (opt.initial_step_s <= 0) st.evaluations += 1;
  const double h_max = opt.max_step_s > 0 ? opt.max_step_s : std::abs(t1 - t0);
  bool last_rejected = false;
  while (direction * (t1 - t) > 0) {
    if (st.accepted + st.rejected >= opt.max_steps)
      throw NumericalError(fmt::format("DOP853: more than {} steps between t = {} s and {} s", opt.max_steps, t0, t1));
    h = std::min(h, h_max);
    const bool final_step = h >= direction * (t1 - t);
    const double hs = final_step ? t1 - t : direction * h;
    if (std::abs(hs) <= 1e-14 * std::max(1.0, std::abs(t)))
      throw NumericalError(fmt::format("DOP853: step size underflow at t = {} s", t));
    compute_stages(f, t, y, hs, K, 1, n_stages);
    st.evaluations += n_stages - 1;
    const VecX y_trial = y + hs * combine(K, a[12].data(), n_stages);
    if (!y_trial.allFinite()) throw NumericalError(fmt::format("DOP853: non-finite state at t = {} s", t + hs));
    const double err = error_norm(K, hs, opt.scale(y, y_trial));
    if (err > 1.0) {
      h = std::abs(hs) * std::max(0.2, 0.9 * std::pow(err, -1.0 / 8.0));
      ++st.rejected;
      last_rejected = true;
      continue;
    }
    DenseStep step = finish_step(f, t, y, hs, K, opt.dense);
    st.evaluations += opt.dense ? 4 : 1;
    st.error_sum += err;
    ++st.accepted;
    t = final_step ? t1 : t + hs;
    step.t_new = t;
    y = step.y_new;
    if (opt.project) {
      opt.project(y);
      K[12] = f(t, y);
      ++st.evaluations;
    }
    if (observe) observe(step);
    K[0] = K[12];
    double factor = err == 0.0 ? 10.0 : std::min(10.0, 0.9 * std::pow(err, -1.0 / 8.0));
    if (last_rejected) factor = std::min(1.0, factor);
    last_rejected = false;
    h = std::abs(hs) * factor;
  }
  if (stats != nullptr) *stats = st;
  return y;
}

}  // namespace tidepile::body
