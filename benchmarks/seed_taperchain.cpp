/* PROGRAM taperchain.cpp  --  benchmark transcription

ORIGINAL VERSION: J.M.M. Pfannes (seed, Doney 2008, Appendix A).

A straight transcription of the seed's Appendix A program, kept as the
reference point of `taperchain bench`. The structure is the seed's: pow() per
contact, the overbefore restitution test, velocityVerletStep, walls at both
ends, the seed's radii/masses/strenghtfac, relative coordinates, the small
particle at index 0 next to the wall at x = 0 and the large particle last,
moving with v = -0.01 mm/musec into the chain.

Changes from the seed, none of them inside the integration step:
  - nptles, q (%), xn, dt, nsteps, epsilon, rho, D, rlarge, vnin are
    command-line options (the seed had them as compile-time constants), so
    the arrays are sized at run time;
  - the dump files (same cadence as the seed, every idump = idiagp = 20000
    steps) go to --dump DIR; without it they go to /dev/null;
  - main() times the integration loop (wall: steady_clock; CPU: the
    thread's CPU clock, robust on a shared machine) and watches the small
    particle (index 0) for the first maximum of its kinetic energy
    (m v a changes sign from + to -, above 1e-6 of the input energy), which it
    refines on the cubic Hermite interpolant of v (as discrete/observables.py
    does) and prints with the timing as key = value lines.

Compile:  g++ -O3 -o seed_taperchain seed_taperchain.cpp
Run:      seed_taperchain --nptles 20 --q 0 --dt 0.001 --nsteps 500000

scale of problem: mm-mg-musec (mimimu)
in this scale unit of force: 1000 N
in this scale unit of energy: 1 J
*/

#include <cmath>
#include <iostream>
#include <fstream>
#include <cstdlib>
#include <cstring>
#include <string>
#include <sstream>
#include <vector>
#include <chrono>
#include <ctime>

using namespace std;

int nptles = 20;                   // (# particles)
double rho = 4.42;                 // (density (mg/mm^3)), Ti6Al4V
double D = 0.01206;                // (quantity D (mm^2/kN)), Ti6Al4V
double rlarge = 5.0;               // (radius of large ptle (mm))
double q = 0.0;                    // (tapering factor (%))
double xn = 2.5;                   // (exponent in potential)
double dt = 0.00001;               // (timestepwidth (musec))
unsigned int nsteps = 100000000;   // (# steps integration loop)
const int idiagp = 20000;          // (stepwidth diagnostics)
const int idump = 20000;           // (stepwidth dump)
const double v1in = 0.0;           // (initial v small ptle (mm/musec))
double vnin = -0.01;               // initial v large ptle (mm/musec))
double epsilon = 1.0;              // ((1 - restitution factor) all ptles)

ofstream readme;                   // global scope fcts
ofstream EnergyImpulse;

void radii (double rlocal[]) {
  rlocal[nptles-1] = rlarge;
  if (q == 0)                      // avoid roundoff errors w/out tapering
    for (int i = 0; i < nptles-1; i++)
      rlocal[i] = rlarge;
  else
    for (int i = 2; i < nptles+1; i++)
      rlocal[nptles-i] = rlocal[nptles-i+1] * (1 - q*0.01);
}

void masses (double r[], double masslocal[]) {
  const double pi = 4 * atan(1.0);
  const double masslarge = (4.0/3.0) * pi * rlarge*rlarge*rlarge * rho;
  masslocal[nptles-1] = masslarge;
  if (q == 0)                      // avoid roundoff errors w/out tapering
    for (int i = 0; i < nptles-1; i++)
      masslocal[i] = masslarge;
  else
    for (int i = 0; i < nptles-1; i++)
      masslocal[i] = r[i]*r[i]*r[i] * masslarge / (rlarge*rlarge*rlarge);
}

void strenghtfac (double r[], double alocal[]) {
  alocal[0] = (2.0 / (5.0 * D)) * (sqrt(r[0]));
  alocal[nptles] = (2.0 / (5.0 * D)) * (sqrt(r[nptles-1]));
  if (q == 0)                      // avoid roundoff errors w/out tapering
    for (int i = 1; i < nptles; i++)
      alocal[i] = (2.0 / (5.0*D)) * (sqrt(0.5*rlarge));
  else
    for (int i = 1; i < nptles; i++)
      alocal[i] = (2.0 / (5.0 * D)) * (sqrt((r[i]*r[i-1])/(r[i]+r[i-1])));
}

// initialpos prints absolute initial positions, not for calculations
void initialpos (double r[], double xInitiallocal[]) {
  if (q == 0)                      // avoid roundoff errors w/out tapering
    for (int i = 0; i < nptles; i++)
      xInitiallocal[i] = (2.0*(i+1) - 1) * rlarge;
  else {
    xInitiallocal[0] = r[0];
    for (int i = 1; i < nptles; i++)
      xInitiallocal[i] = xInitiallocal[i-1] + r[i-1] + r[i];
  }
}

// absolutpos prints absolute positions to ptle files, not for calculations
void absolutpos (double r[], double x[],
                 double xInitial[], double xAbsolutlocal[]) {
  for (int i = 0; i < nptles; i++)
    xAbsolutlocal[i] = xInitial[i] + x[i];
}

void computeAccelerations (double x[], double a[], double r[],
                           double acc[], double overbefore[],
                           double mass[], double& pot) {
  pot = 0.0;                       // every call calculates new pot contributions
  for (int i = 0; i < nptles; i++) // zeroing all acc in every call
    acc[i] = 0.0;                  // (= every timestep)
  /****** potential/force between neighboring ptles **************/
  for (int i = 0; i < nptles-1; i++) {
    if (x[i] > x[i+1]) {           // only when overlap
      double over = x[i] - x[i+1];
      double overnm1 = pow(over, (xn - 1.0));
      pot += over * overnm1 * a[i+1];
      double forceBetw = a[i+1] * xn * overnm1;
      double forceFactor;
      if (overbefore[i+1] < over)  // when compressing
        forceFactor = 1.0;
      else forceFactor = epsilon;  // when decompressing
      forceBetw *= forceFactor;    // dim acc: force
      acc[i] -= forceBetw;         // sign(-): towards smaller x
      acc[i+1] += forceBetw;       // sign(+): towards larger x
      overbefore[i+1] = over;      // update for next timestep
    }
    else overbefore[i+1] = 0.0;    // reset when no overlap
  }
  /** potential/force between fixed wall (small, x=0) <-> small ptle **/
  if (x[0] < 0) {
    double over = -x[0];
    double overnm1 = pow(over, (xn - 1.0));
    pot += over * overnm1 * a[0];
    double forceSmall = a[0] * xn * overnm1;
    double forceFactor;
    if (overbefore[0] < over)
      forceFactor = 1.0;
    else forceFactor = epsilon;
    forceSmall *= forceFactor;
    acc[0] += forceSmall;
    overbefore[0] = over;
  }
  else overbefore[0] = 0.0;
  /*** potential/force between fixed wall (large) <-> large ptle *****/
  if (x[nptles-1] > 0) {
    double over = x[nptles-1];
    double overnm1 = pow(over, (xn - 1.0));
    pot += over * overnm1 * a[nptles];
    double forceLarge = a[nptles] * xn * overnm1;
    double forceFactor;
    if (overbefore[nptles] < over)
      forceFactor = 1.0;
    else forceFactor = epsilon;
    forceLarge *= forceFactor;
    acc[nptles-1] -= forceLarge;
    overbefore[nptles] = over;
  }
  else overbefore[nptles] = 0.0;
  /***** real dim of acc: division by mass *******/
  for (int i = 0; i < nptles; i++)
    acc[i] /= mass[i];
}

void velocityVerletStep (double x[], double v[], double acc[],
                         double a[], double r[], double overbefore[],
                         double mass[], double& pot) {
  for (int j = 0; j < nptles; j++) {
    x[j] += v[j] * dt + 0.5 * acc[j] * dt*dt;
    v[j] += 0.5 * acc[j] * dt;
  }
  computeAccelerations (x, a, r, acc, overbefore, mass, pot);
  for (int j = 0; j < nptles; j++)
    v[j] += 0.5 * acc[j] * dt;
}

void ptleHeader (ofstream* print, int k) {
  (* print) << "# ptle " << k+1 << ": time (musec)" << '\t' << "x (mm)"
            << '\t' << "v (mm/musec)" << '\t' << "a (mm/musec^2)"
            << '\t' << "kin. E. (J)" << '\t' << "f (kN)" << '\t'
            << "impulse (mg*mm/musec)" << '\t' << "xRelative (mm)" << '\n';
}

void dumpData (double t, double mass[], double v[], double acc[],
               double r[], double x[],                 // scope absolutpos
               double xInitial[], double xAbsolut[],
               ofstream* print, int k) {
  vector<double> keDumpPt(nptles); // new arrays for dumping data
  vector<double> vDumpPt(nptles);  // since arrays pass by argument
  vector<double> accDumpPt(nptles);// dump data manipulated
  vector<double> xDumpPt(nptles);
  keDumpPt[k] = 0.5 * mass[k] * v[k]*v[k];
  if (keDumpPt[k] < 1.0e-20) keDumpPt[k] = 0.0; // set small values to zero
  vDumpPt[k] = v[k];
  if (vDumpPt[k] < 1.0e-20 && vDumpPt[k] > -1.0e-20) vDumpPt[k] = 0.0;
  accDumpPt[k] = acc[k];
  if (accDumpPt[k] < 1.0e-20 && accDumpPt[k] > -1.0e-20) accDumpPt[k] = 0.0;
  xDumpPt[k] = x[k];
  if (xDumpPt[k] < 1.0e-20 && xDumpPt[k] > -1.0e-20) xDumpPt[k] = 0.0;
  absolutpos (r, x, xInitial, xAbsolut); // calculate absolute pos.
  (* print) << t << '\t' << xAbsolut[k] << '\t' << vDumpPt[k] << '\t'
            << accDumpPt[k] << '\t' << keDumpPt[k] << '\t'
            << accDumpPt[k]*mass[k] << '\t'
            << mass[k]*vDumpPt[k] << '\t' << xDumpPt[k] << '\n';
}

void dumpEnergyImpulse (double t, double kelocal, double telocal, double pot,
                        double ptotallocal, double mass[], double v[]) {
  kelocal = 0.0;
  ptotallocal = 0.0;
  double absptotallocal = 0.0;     // scope only within function
  for (int j = 0; j < nptles; j++) {
    kelocal += mass[j] * v[j]*v[j];
    ptotallocal += mass[j] * v[j];
    absptotallocal += mass[j] * abs(v[j]);
  }
  kelocal *= 0.5;
  telocal = kelocal + pot;
  double potDump = pot;
  if (kelocal < 1.0e-20) kelocal = 0.0; // set very small values to zero
  if (ptotallocal < 1.0e-20 && ptotallocal > -1.0e-20) ptotallocal = 0.0;
  if (telocal < 1.0e-20) telocal = 0.0;
  if (potDump < 1.0e-20) potDump = 0.0;
  if (absptotallocal < 1.0e-20) absptotallocal = 0.0;
  EnergyImpulse.precision(16);
  EnergyImpulse << t << '\t' << kelocal << '\t' << potDump << '\t'
                << telocal << '\t' << absptotallocal << '\t'
                << ptotallocal << '\n';
}

void readmeInfo (double ke, double pot, double te, double ptotal,
                 double ke1in, double kenin, double p1in, double pnin,
                 double r[], double xInitial[], double mass[],
                 double a[]) {
  readme << '\t' << ":-) *** TAPERCHAIN within walls *** (-:" << '\n' << '\n';
  readme << "parameter of this run: " << '\n' << '\n';
  readme << "total number of particles: " << '\t' << nptles << '\n';
  readme << "density of particles (mg/mm^3): " << '\t' << rho << '\n';
  readme << "quantity D of particles (mm^2/N): " << '\t' << D << '\n';
  readme << "radius of large ptle (mm): " << '\t' << rlarge << '\n';
  readme << "tapering factor (%): " << '\t' << '\t' << '\t' << q << '\n';
  readme << "exponent in potential: " << '\t' << '\t' << '\t' << xn << '\n';
  readme << "timestepwidth (musec): " << '\t' << '\t' << dt << '\n';
  readme << "# steps integration loop: " << '\t' << nsteps << '\n';
  readme << "stepwidth diagnostics: " << '\t' << '\t' << "every "
         << idiagp << " timesteps" << '\n';
  readme << "stepwidth dump: " << '\t' << '\t' << "every "
         << idump << " timesteps" << '\n';
  readme << "initial v small ptle (mm/musec): " << '\t' << v1in << '\n';
  readme << "initial v large ptle (mm/musec): " << '\t' << vnin << '\n';
  readme << "restitution factor for all ptles: " << '\t' << 1-epsilon << '\n' << '\n';
  readme << "total length of run (musec): " << '\t' << dt * nsteps << '\n';
  readme << "total rows recorded for .EneImp file: " << '\t' << '\t'
         << nsteps/idiagp +1 << '\n';
  readme << "total rows recorded for particle files: " << '\t'
         << nsteps/idump +1 << '\n' << '\n';
  readme << "Initial system info (t=0): " << '\n' << '\n';
  readme << "kin. E. (J)" << '\t' << "pot. E. (J)" << '\t'
         << "tot. E. (J)" << '\t' << "total impulse (mg*mm/musec)" << '\n';
  readme << ke << '\t' << pot << '\t' << te << '\t' << ptotal << '\n' << '\n';
  readme << "kin. E. of small particle (J): " << '\t' << ke1in << '\n';
  readme << "kin. E. of large particle (J): " << '\t' << kenin << '\n';
  readme << "impulse of small particle (mg*mm/musec): " << '\t' << p1in << '\n';
  readme << "impulse of large particle (mg*mm/musec): " << '\t' << pnin << '\n' << '\n';
  readme << "particle radii (mm): " << '\n';
  for (int i=0; i < nptles; i++) readme << r[i] << '\t';
  readme << '\n' << '\n';
  readme << "initial particle positions (mm): " << '\n';
  for (int i=0; i < nptles; i++) readme << xInitial[i] << '\t';
  readme << '\n' << '\n';
  readme << "total length of one dimensional alignment (mm): " << '\t'
         << xInitial[nptles-1] + r[nptles-1] << '\n' << '\n';
  readme << "particle masses (mg): " << '\n';
  for (int i=0; i < nptles; i++) readme << mass[i] << '\t';
  readme << '\n' << '\n';
  readme << "particle interaction strenghts (0.0316*N/mm^(3/2)): " << '\n';
  for (int i=0; i < nptles+1; i++) readme << a[i] << '\t';
  readme << '\n';
}

/* Extremum of the cubic Hermite interpolant of v on [0, h] (slopes a0, a1):
   the benchmark's peak refinement, same formula as discrete/observables.py. */
double hermitePeak (double y0, double d0, double y1, double d1, double h) {
  double delta = y1 - y0;
  double c2 = 3.0 * delta - h * (2.0 * d0 + d1);
  double c3 = h * (d0 + d1) - 2.0 * delta;
  double qa = 3.0 * c3, qb = 2.0 * c2, qc = h * d0;
  double s = 1.0;
  if (fabs(qa) < 1e-300) {
    if (qb != 0.0) s = -qc / qb;
  } else {
    double disc = qb * qb - 4.0 * qa * qc;
    if (disc < 0.0) disc = 0.0;
    double qq = -0.5 * (qb + copysign(sqrt(disc), qb));
    double s1 = qq / qa, s2 = (qq != 0.0) ? qc / qq : 0.0;
    bool in1 = s1 >= -1e-12 && s1 <= 1.0 + 1e-12, in2 = s2 >= -1e-12 && s2 <= 1.0 + 1e-12;
    if (in1 && in2) s = fmin(s1, s2);
    else if (in1) s = s1;
    else if (in2) s = s2;
    else s = (fabs(d0) < fabs(d1)) ? 0.0 : 1.0;
  }
  s = fmin(fmax(s, 0.0), 1.0);
  return y0 + h * d0 * s + c2 * s * s + c3 * s * s * s;
}

static void usage () {
  cerr << "usage: seed_taperchain [--nptles N] [--q PERCENT] [--xn n] [--dt MUSEC]\n"
          "       [--nsteps STEPS] [--epsilon 1-OMEGA] [--rho MG_MM3] [--D MM2_KN]\n"
          "       [--rlarge MM] [--vnin MM_MUSEC] [--dump DIR]\n";
  exit(2);
}

int main (int argc, char* argv[]) {
  string dumpdir;
  for (int k = 1; k < argc; k++) {
    string key = argv[k];
    if (k + 1 >= argc) usage();
    const char* val = argv[++k];
    if (key == "--nptles") nptles = atoi(val);
    else if (key == "--q") q = atof(val);
    else if (key == "--xn") xn = atof(val);
    else if (key == "--dt") dt = atof(val);
    else if (key == "--nsteps") nsteps = strtoul(val, 0, 10);
    else if (key == "--epsilon") epsilon = atof(val);
    else if (key == "--rho") rho = atof(val);
    else if (key == "--D") D = atof(val);
    else if (key == "--rlarge") rlarge = atof(val);
    else if (key == "--vnin") vnin = atof(val);
    else if (key == "--dump") dumpdir = val;
    else usage();
  }
  if (nptles < 2) usage();

  vector<double> rv(nptles), xv(nptles), xAbsolutv(nptles), xInitialv(nptles),
      vv(nptles), accv(nptles), massv(nptles), av(nptles+1), overbeforev(nptles+1);
  double *r = rv.data(), *x = xv.data(), *xAbsolut = xAbsolutv.data(),
      *xInitial = xInitialv.data(), *v = vv.data(), *acc = accv.data(),
      *mass = massv.data(), *a = av.data(), *overbefore = overbeforev.data();
  double pot;

  string prefix = dumpdir.empty() ? string() : dumpdir + "/";
  readme.open(dumpdir.empty() ? "/dev/null" : (prefix + "taperchain.readme").c_str());
  EnergyImpulse.open(dumpdir.empty() ? "/dev/null" : (prefix + "taperchain.EneImp").c_str());

  radii(r);
  masses(r, mass);
  strenghtfac(r, a);
  initialpos(r, xInitial);

  vector<ofstream> print(nptles);  // one file per particle
  for (int k = 0; k < nptles; k++) {
    string filename;
    ostringstream buffer;
    buffer << prefix << "taperchain_" << k+1 << ".dat";
    filename = dumpdir.empty() ? string("/dev/null") : buffer.str();
    print[k].open(filename.c_str()); // convert string to char
  }
  for (int k = 0; k < nptles; k++) // header for particles
    ptleHeader(& print[k], k);

  // header for .EneImp file
  EnergyImpulse << "# time" << '\t' << "kin. E. (J)" << '\t'
                << '\t' << "pot. E. (J)" << '\t' << '\t'
                << "total E. (J)" << '\t' << '\t'
                << "|(total imp.)| (mg*mm/musec)" << '\t'
                << "total imp. (mg*mm/musec)" << '\n';
  for (int i = 0; i < nptles; i++) { // zeroing
    x[i] = 0.0;                      // relative particle positions for calculation
    v[i] = 0.0;
    acc[i] = 0.0;
    overbefore[i] = 0.0;
  }
  overbefore[nptles] = 0.0;
  double t = 0.0;
  v[0] = v1in;                       // mind special input data
  v[nptles-1] = vnin;
  double ke1in = 0.5 * mass[0] * v[0]*v[0]; // initial kE of edge ptles
  double kenin = 0.5 * mass[nptles-1] * v[nptles-1]*v[nptles-1];
  double p1in = mass[0] * v[0];     // initial impulse of edge particles
  double pnin = mass[nptles-1] * v[nptles-1];
  computeAccelerations (x, a, r, acc, overbefore, mass, pot);
                                     // call for initial potential energy
  double ke = 0.0;                   // checking for initial system energy
  double ptotal = 0.0;
  for (int i = 0; i < nptles; i++) {
    acc[i] = 0.0;  // reset acc for verlet in case of initial overlap
    ke += mass[i] * v[i]*v[i];
    ptotal += mass[i] * v[i];
  }
  ke *= 0.5;                         // initial total system energy
  double te = pot + ke;
  readmeInfo (ke, pot, te, ptotal, ke1in, kenin, p1in, pnin,
              r, xInitial, mass, a);

  // benchmark: first kinetic-energy peak of the small particle (index 0)
  const double threshold = 1.0e-6 * kenin;
  bool found = false;
  double vPrev = v[0], aPrev = acc[0], kePeak = 0.0, tPeak = 0.0, keSampled = 0.0;
  unsigned int stepPeak = 0;

  timespec cpu0, cpu1;               // benchmark: wall and CPU time of the loop
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu0);
  auto start = chrono::steady_clock::now();
  for (unsigned int i = 0; i < nsteps+1; i++) {
    t = i * dt;
    velocityVerletStep (x, v, acc, a, r, overbefore, mass, pot);
    if (!found) {
      if (vPrev * aPrev > 0.0 && v[0] * acc[0] <= 0.0
          && 0.5 * mass[0] * v[0]*v[0] > threshold) {
        found = true;
        stepPeak = i;
        tPeak = t;
        keSampled = 0.5 * mass[0] * fmax(vPrev*vPrev, v[0]*v[0]);
        double vPeak = hermitePeak(vPrev, aPrev, v[0], acc[0], dt);
        kePeak = 0.5 * mass[0] * vPeak*vPeak;
      }
      vPrev = v[0];
      aPrev = acc[0];
    }
    /********* check system energy, plot data *****************/
    if ((i % idiagp) == 0) {
      dumpEnergyImpulse(t, ke, te, pot, ptotal, mass, v);
    }
    /******** check particle energy, plot data *****************/
    if ((i % idump) == 0) {
      for (int k = 0; k < nptles; k++) {
        dumpData(t, mass, v, acc,            // scope dumpData
                 r, x, xInitial, xAbsolut,   // scope absolutpos
                 & print[k], k);
      }
    }
  }
  double elapsed = chrono::duration<double>(chrono::steady_clock::now() - start).count();
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &cpu1);
  double cpu = (cpu1.tv_sec - cpu0.tv_sec) + 1e-9 * (cpu1.tv_nsec - cpu0.tv_nsec);

  double keEnd = 0.0;
  for (int j = 0; j < nptles; j++) keEnd += 0.5 * mass[j] * v[j]*v[j];
  cout.precision(17);
  cout << "nptles = " << nptles << '\n'
       << "steps = " << (unsigned long) nsteps + 1 << '\n'
       << "dt_us = " << dt << '\n'
       << "elapsed_s = " << elapsed << '\n'
       << "cpu_s = " << cpu << '\n'
       << "ns_per_grain_step = " << 1e9 * elapsed / ((double) (nsteps + 1.0) * nptles) << '\n'
       << "KE_in_J = " << kenin << '\n'
       << "peak_found = " << (found ? 1 : 0) << '\n'
       << "peak_step = " << stepPeak << '\n'
       << "t_peak_bracket_us = " << tPeak << '\n'
       << "KE_peak_J = " << kePeak << '\n'
       << "E_K = " << kePeak / kenin << '\n'
       << "E_K_sampled = " << keSampled / kenin << '\n'
       << "energy_end_J = " << keEnd + pot << '\n';

  readme.close();
  EnergyImpulse.close();
  for (int k = 0; k < nptles; k++) // closing particle files
    print[k].close();
  return 0;
}
