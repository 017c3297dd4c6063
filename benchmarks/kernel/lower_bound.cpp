// viscocrack benchmarks: standalone lower bound of one kelvin/break time step.
//
// Reads the same LAMMPS data file as the benchmark decks (atom_style bond, as written
// by viscocrack.workflows.lattice.write_data), keeps positions, velocities and forces in
// flat interleaved (x, y) arrays and bonds as index pairs grouped by their lower atom
// (CSR), and runs the step of the kelvin/break deck with nothing else:
//
//   velocity Verlet (fix nve) on every atom that is not a grip (grip atom types get
//   1/m = 0, so they never move), 2D only (fix enforce2d),
//   F_i = -[K (r - r0) + eta0 n.(v_i - v_j)] n  on every intact bond,
//   a bond breaks for good in the first force evaluation with |r - r0| > u_th
//   (per bond type; the seed bonds have u_th = 0 and break in the setup evaluation).
//
// No MPI, no ghost atoms, no neighbour lists, no energy books, no output during the
// loop.  A broken bond is removed from its row (the row's last bond moves into its slot).
// The two half kicks that meet between steps are done in one pass over the atoms,
// which also zeroes the forces; the arithmetic is that of velocity Verlet.
//
// Build:  g++ -O3 -march=native -std=c++17 -o lower_bound lower_bound.cpp
// Run:    lower_bound DATA STEPS [--dt 0.05] [--K 1] [--r0 1] [--eta0 1]
//                     [--uth TYPE:VALUE ...] [--grip-types 2,3]
// Prints one line of JSON: atoms, bonds, steps, loop seconds, Matom-steps/s, bonds
// broken, final kinetic energy, bytes per atom of the arrays, peak RSS.

#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

[[noreturn]] void die(const std::string &msg)
{
  std::fprintf(stderr, "lower_bound: %s\n", msg.c_str());
  std::exit(2);
}

struct Data {
  long natoms = 0, nbonds = 0;
  int natomtypes = 0, nbondtypes = 0;
  std::vector<double> mass;     // by atom type (1-based)
  std::vector<long> id;         // atom ID of each atom, in file order
  std::vector<int> type;        // atom type
  std::vector<double> x, y;     // positions
  std::vector<long> b1, b2;     // bond atom IDs
  std::vector<int> btype;       // bond type
};

// the line without a trailing comment, trimmed
std::string clean(const char *s)
{
  std::string t(s);
  auto h = t.find('#');
  if (h != std::string::npos) t.erase(h);
  size_t a = t.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  size_t b = t.find_last_not_of(" \t\r\n");
  return t.substr(a, b - a + 1);
}

Data read_data(const char *path)
{
  FILE *fp = std::fopen(path, "r");
  if (!fp) die(std::string("cannot open ") + path);
  Data d;
  std::vector<char> buf(1 << 16);
  enum { HEADER, MASSES, ATOMS, BONDS, OTHER } sec = HEADER;
  bool first = true;
  while (std::fgets(buf.data(), (int) buf.size(), fp)) {
    if (first) { first = false; continue; }    // title line
    std::string line = clean(buf.data());
    if (line.empty()) continue;
    if (line == "Masses") { sec = MASSES; continue; }
    if (line == "Atoms") { sec = ATOMS; continue; }
    if (line == "Bonds") { sec = BONDS; continue; }
    if (std::isalpha((unsigned char) line[0])) { sec = OTHER; continue; }
    const char *s = line.c_str();
    char *e = nullptr;
    if (sec == HEADER) {
      long n = std::strtol(s, &e, 10);
      std::string what = clean(e);
      if (what == "atoms") d.natoms = n;
      else if (what == "bonds") d.nbonds = n;
      else if (what == "atom types") d.natomtypes = (int) n;
      else if (what == "bond types") d.nbondtypes = (int) n;
      if (what == "atom types") d.mass.assign(d.natomtypes + 1, 1.0);
    } else if (sec == MASSES) {
      long t = std::strtol(s, &e, 10);
      if (t < 1 || t > d.natomtypes) die("bad atom type in Masses");
      d.mass[t] = std::strtod(e, &e);
    } else if (sec == ATOMS) {    // atom-ID molecule-ID atom-type x y z
      long id = std::strtol(s, &e, 10);
      std::strtol(e, &e, 10);
      int t = (int) std::strtol(e, &e, 10);
      double xx = std::strtod(e, &e);
      double yy = std::strtod(e, &e);
      d.id.push_back(id);
      d.type.push_back(t);
      d.x.push_back(xx);
      d.y.push_back(yy);
    } else if (sec == BONDS) {    // bond-ID bond-type atom1 atom2
      std::strtol(s, &e, 10);
      int t = (int) std::strtol(e, &e, 10);
      long i = std::strtol(e, &e, 10);
      long j = std::strtol(e, &e, 10);
      d.btype.push_back(t);
      d.b1.push_back(i);
      d.b2.push_back(j);
    }
  }
  std::fclose(fp);
  if ((long) d.id.size() != d.natoms) die("Atoms section does not match the atom count");
  if ((long) d.b1.size() != d.nbonds) die("Bonds section does not match the bond count");
  return d;
}

// peak resident set of this program image (VmHWM; ru_maxrss would also count the
// process this one was forked from before its exec)
double peak_rss_mb()
{
  if (FILE *fp = std::fopen("/proc/self/status", "r")) {
    char line[256];
    while (std::fgets(line, sizeof line, fp))
      if (std::strncmp(line, "VmHWM:", 6) == 0) {
        std::fclose(fp);
        return std::atof(line + 6) / 1024.0;    // kB
      }
    std::fclose(fp);
  }
  struct rusage ru;
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss / 1024.0;    // Linux: kB
}

// The bond loop: spring + dashpot + break test over the bonds stored by their lower
// atom (CSR: the bonds of atom i, all with partner j > i, are bj[start[i] .. start[i] +
// count[i])).  The force on i is summed in registers and stored once per atom, which
// removes the store-to-load chain through f[i] that a flat list of (i, j) pairs sorted by
// i has.  Returns the number of bonds broken; a broken bond is dropped from its row
// (the row's last bond moves into its slot).
__attribute__((noinline)) long bond_forces(const long n, const double *__restrict x,
                                           const double *__restrict v, double *__restrict f,
                                           const long *__restrict start, int *__restrict count,
                                           int *__restrict bj, double *__restrict bu,
                                           const double K, const double r0, const double eta0)
{
  long nbroken = 0;
  for (long i = 0; i < n; i++) {
    const long k0 = start[i];
    long k1 = k0 + count[i];
    if (k1 == k0) continue;
    const double xi = x[2 * i], yi = x[2 * i + 1];
    const double vxi = v[2 * i], vyi = v[2 * i + 1];
    double fxi = 0.0, fyi = 0.0;
    for (long k = k0; k < k1;) {
      const int j = bj[k];
      const double dx = xi - x[2 * j];
      const double dy = yi - x[2 * j + 1];
      const double r = std::sqrt(dx * dx + dy * dy);
      const double dr = r - r0;
      if (__builtin_expect(std::fabs(dr) > bu[k], 0)) {    // break for good
        k1--;
        bj[k] = bj[k1];
        bu[k] = bu[k1];
        count[i]--;
        nbroken++;
        continue;
      }
      const double rinv = 1.0 / r;
      const double vn = (dx * (vxi - v[2 * j]) + dy * (vyi - v[2 * j + 1])) * rinv;
      const double fb = -(K * dr + eta0 * vn) * rinv;
      fxi += dx * fb;
      fyi += dy * fb;
      f[2 * j] -= dx * fb;
      f[2 * j + 1] -= dy * fb;
      k++;
    }
    f[2 * i] += fxi;
    f[2 * i + 1] += fyi;
  }
  return nbroken;
}

}    // namespace

int main(int argc, char **argv)
{
  if (argc < 3) die("usage: lower_bound DATA STEPS [--dt X] [--K X] [--r0 X] [--eta0 X] "
                    "[--uth TYPE:VALUE ...] [--grip-types 2,3]");
  const char *path = argv[1];
  const long steps = std::atol(argv[2]);
  double dt = 0.05, K = 1.0, r0 = 1.0, eta0 = 1.0;
  std::vector<std::pair<int, double>> uth_set = {{1, 0.1}, {2, 0.0}};
  std::vector<int> grips = {2, 3};
  for (int a = 3; a < argc; a++) {
    std::string k = argv[a];
    if (a + 1 >= argc) die("option " + k + " needs a value");
    std::string v = argv[++a];
    if (k == "--dt") dt = std::atof(v.c_str());
    else if (k == "--K") K = std::atof(v.c_str());
    else if (k == "--r0") r0 = std::atof(v.c_str());
    else if (k == "--eta0") eta0 = std::atof(v.c_str());
    else if (k == "--uth") {
      auto c = v.find(':');
      if (c == std::string::npos) die("--uth wants TYPE:VALUE");
      int t = std::atoi(v.substr(0, c).c_str());
      double u = std::atof(v.substr(c + 1).c_str());
      bool found = false;
      for (auto &p : uth_set)
        if (p.first == t) { p.second = u; found = true; }
      if (!found) uth_set.emplace_back(t, u);
    } else if (k == "--grip-types") {
      grips.clear();
      const char *s = v.c_str();
      char *e = nullptr;
      while (*s) {
        grips.push_back((int) std::strtol(s, &e, 10));
        s = (*e == ',') ? e + 1 : e;
        if (e == s && *s) die("bad --grip-types");
      }
    } else die("unknown option " + k);
  }

  Data d = read_data(path);
  const long n = d.natoms;

  // atom ID -> index
  long maxid = 0;
  for (long id : d.id) maxid = std::max(maxid, id);
  std::vector<int> index(maxid + 1, -1);
  for (long i = 0; i < n; i++) index[d.id[i]] = (int) i;

  std::vector<double> uth_of_type(d.nbondtypes + 1, 0.1);
  for (auto &p : uth_set)
    if (p.first >= 1 && p.first <= d.nbondtypes) uth_of_type[p.first] = p.second;

  // flat state: interleaved (x, y)
  std::vector<double> X(2 * n), V(2 * n, 0.0), F(2 * n, 0.0), IM(n);
  for (long i = 0; i < n; i++) {
    X[2 * i] = d.x[i];
    X[2 * i + 1] = d.y[i];
    bool grip = false;
    for (int g : grips) grip |= (d.type[i] == g);
    IM[i] = grip ? 0.0 : 1.0 / d.mass[d.type[i]];
  }
  // bonds -> rows of the lower-index atom (CSR), in file order within a row
  const long m = d.nbonds;
  std::vector<long> START(n + 1, 0);
  std::vector<int> COUNT(n, 0), BJ(m);
  std::vector<double> BU(m);
  for (long b = 0; b < m; b++) {
    int i = index[d.b1[b]], j = index[d.b2[b]];
    if (i < 0 || j < 0) die("bond to an unknown atom");
    COUNT[std::min(i, j)]++;
  }
  for (long i = 0; i < n; i++) START[i + 1] = START[i] + COUNT[i];
  std::fill(COUNT.begin(), COUNT.end(), 0);
  for (long b = 0; b < m; b++) {
    int i = index[d.b1[b]], j = index[d.b2[b]];
    if (j < i) std::swap(i, j);
    const long k = START[i] + COUNT[i]++;
    BJ[k] = j;
    BU[k] = uth_of_type[d.btype[b]];
  }
  d = Data();    // free the parse buffers

  double *__restrict x = X.data();
  double *__restrict v = V.data();
  double *__restrict f = F.data();
  const double *__restrict im = IM.data();
  const long *__restrict start = START.data();
  int *__restrict count = COUNT.data();
  int *__restrict bj = BJ.data();
  double *__restrict bu = BU.data();
  long broken = 0;

  // the bond loop's own time, to set it beside a bond style's share of LAMMPS's loop
  double bond_sec = 0.0;
  auto forces = [&]() {
    const auto b0 = std::chrono::steady_clock::now();
    broken += bond_forces(n, x, v, f, start, count, bj, bu, K, r0, eta0);
    bond_sec += std::chrono::duration<double>(std::chrono::steady_clock::now() - b0).count();
  };

  const double h = 0.5 * dt;
  // setup: the force evaluation before the first step (the seed bonds break here)
  forces();
  const long broken_setup = broken;
  bond_sec = 0.0;

  auto t0 = std::chrono::steady_clock::now();
  for (long s = 0; s < steps; s++) {
    if (s == 0) {
      for (long i = 0; i < n; i++) {    // first half kick, drift, zero forces
        const double w = h * im[i];
        for (int c = 0; c < 2; c++) {
          v[2 * i + c] += w * f[2 * i + c];
          x[2 * i + c] += dt * v[2 * i + c];
          f[2 * i + c] = 0.0;
        }
      }
    } else {
      for (long i = 0; i < n; i++) {    // last half kick of step s-1, first of s, drift, zero
        const double w = h * im[i];
        for (int c = 0; c < 2; c++) {
          const double fk = w * f[2 * i + c];
          v[2 * i + c] += fk;
          v[2 * i + c] += fk;
          x[2 * i + c] += dt * v[2 * i + c];
          f[2 * i + c] = 0.0;
        }
      }
    }
    forces();
  }
  for (long i = 0; i < n; i++) {    // last half kick of the last step
    const double w = h * im[i];
    v[2 * i] += w * f[2 * i];
    v[2 * i + 1] += w * f[2 * i + 1];
  }
  auto t1 = std::chrono::steady_clock::now();
  const double sec = std::chrono::duration<double>(t1 - t0).count();

  double ke = 0.0;
  for (long i = 0; i < n; i++)
    if (im[i] > 0.0) ke += 0.5 * (v[2 * i] * v[2 * i] + v[2 * i + 1] * v[2 * i + 1]) / im[i];

  // arrays of the loop: x, v, f (2 doubles each), 1/m, row start and count per atom;
  // partner index and u_th per bond
  const double bytes = (7.0 * sizeof(double) + sizeof(long) + sizeof(int)) * n +
      (sizeof(int) + sizeof(double)) * (double) m;
  std::printf("{\"atoms\": %ld, \"bonds\": %ld, \"steps\": %ld, \"loop_s\": %.6f, \"bond_s\": %.6f, "
              "\"matom_steps_per_s\": %.4f, \"broken\": %ld, \"broken_setup\": %ld, "
              "\"ke\": %.10g, \"array_bytes_per_atom\": %.2f, \"peak_rss_mb\": %.2f}\n",
              n, m, steps, sec, bond_sec, n * (double) steps / sec / 1e6, broken, broken_setup, ke,
              bytes / n, peak_rss_mb());
  return 0;
}
