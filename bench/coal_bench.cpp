// coal_bench.cpp -- coal's C++ distance queries (the library of the `coal` wheel) on the pair sets
// written by bench/coal_cpp.py, timed with timing.h's loop; geo_bench.c times runtime/csrc/geometry.c
// on the very same files.
//
//   coal_bench check DIR                      write DIR/<set>.coal.bin and <set>.coal-tight.bin: the
//                                             distance of every pair by the two requests below
//   coal_bench time DIR [repeats] [target_us] [set,set,...]
//
// DIR/sets.txt, one line per set: `name M shared ka_1 kb_1 .. ka_M kb_M` -- one timed call evaluates
// the M pairs of pool entry k (k cycles over POOL entries); kinds 0 sphere, 1 capsule, 2 cylinder.
// DIR/<name>.a.bin, <name>.b.bin: POOL*M rows [p0 (3), p1 (3), r] (a sphere: p0 = centre), metres.
// shared = 1: pair j's two shapes have the same size in every entry (a robot's primitives moving), so
// one coal geometry per pair slot j and only the placements change, as a coal user would hold them.
//
// Timed, per set: "coal" = coal::distance(geometry, placement, geometry, placement, request, result)
// with the default request (GJK/EPA tolerance 1e-6, signed distance, nearest points); "coal-functor" =
// the same query through one prebuilt coal::ComputeDistance per pair (no per-call dispatch or solver
// construction: coal's fastest path for a fixed pair of geometries); "coal-tight" = the functor with
// GJK and EPA tolerances 1e-9 (the accuracy tests/test_geometry.py compares at; ours stops GJK at a
// relative duality gap of 1e-13).
#include <coal/distance.h>
#include <coal/shape/geometric_shapes.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "timing.h"

typedef std::shared_ptr<coal::CollisionGeometry> Geom;

static void fail(const std::string &m)
{
    std::cerr << "coal_bench: " << m << "\n";
    std::exit(2);
}

struct Set {
    std::string name;
    int m = 0;
    bool shared = false;
    std::vector<int> ka, kb;
    std::vector<Geom> ga, gb;                        // per slot j (shared) or per k*m + j
    std::vector<coal::Transform3s> ta, tb;           // per k*m + j
    std::vector<std::unique_ptr<coal::ComputeDistance>> fn;   // per geometry pair
    size_t g(long k, int j) const { return shared ? (size_t)j : (size_t)(k * m + j); }
};

// coal's shapes are centred on their frame origin with the axis along z; lz is the full length.
static Geom shape(int kind, const double *row)
{
    const double r = row[6];
    const double L = std::sqrt((row[3] - row[0]) * (row[3] - row[0]) + (row[4] - row[1]) * (row[4] - row[1]) +
                               (row[5] - row[2]) * (row[5] - row[2]));
    if (kind == 0) return Geom(new coal::Sphere(r));
    if (kind == 1) return Geom(new coal::Capsule(r, L));
    if (kind == 2) return Geom(new coal::Cylinder(r, L));
    fail("unknown kind");
    return Geom();
}

static coal::Transform3s placement(int kind, const double *row)
{
    coal::Vec3s p0(row[0], row[1], row[2]), p1(row[3], row[4], row[5]);
    if (kind == 0) return coal::Transform3s(coal::Matrix3s::Identity(), p0);
    coal::Vec3s e = (p1 - p0).normalized();
    int i;
    e.cwiseAbs().minCoeff(&i);
    coal::Vec3s x = e.cross(coal::Vec3s::Unit(i)).normalized();
    coal::Matrix3s R;
    R << x, e.cross(x), e;
    return coal::Transform3s(R, (p0 + p1) / 2);
}

static std::vector<Set> read_sets(const char *dir)
{
    std::ifstream in(std::string(dir) + "/sets.txt");
    if (!in) fail(std::string("cannot open ") + dir + "/sets.txt");
    std::vector<Set> sets;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream ls(line);
        Set s;
        int shared;
        if (!(ls >> s.name >> s.m >> shared)) continue;
        s.shared = shared != 0;
        s.ka.resize(s.m);
        s.kb.resize(s.m);
        for (int j = 0; j < s.m; ++j)
            if (!(ls >> s.ka[j] >> s.kb[j])) fail("malformed sets.txt line for " + s.name);
        const double *A = bench_pool(dir, (s.name + ".a").c_str(), 7 * s.m);
        const double *B = bench_pool(dir, (s.name + ".b").c_str(), 7 * s.m);
        for (long k = 0; k < POOL; ++k)
            for (int j = 0; j < s.m; ++j) {
                const double *a = A + 7 * (k * s.m + j), *b = B + 7 * (k * s.m + j);
                s.ta.push_back(placement(s.ka[j], a));
                s.tb.push_back(placement(s.kb[j], b));
                if (!s.shared || k == 0) {
                    s.ga.push_back(shape(s.ka[j], a));
                    s.gb.push_back(shape(s.kb[j], b));
                }
            }
        for (size_t i = 0; i < s.ga.size(); ++i)
            s.fn.emplace_back(new coal::ComputeDistance(s.ga[i].get(), s.gb[i].get()));
        sets.push_back(std::move(s));
    }
    return sets;
}

static double query(const Set &s, long k, const coal::DistanceRequest &req, coal::DistanceResult &res)
{
    double sum = 0.0;
    for (int j = 0; j < s.m; ++j) {
        const size_t i = (size_t)(k * s.m + j), g = s.g(k, j);
        res.clear();
        sum += coal::distance(s.ga[g].get(), s.ta[i], s.gb[g].get(), s.tb[i], req, res);
    }
    return sum;
}

static coal::DistanceRequest tight_request()
{
    coal::DistanceRequest r;
    r.gjk_tolerance = r.epa_tolerance = 1e-9;
    return r;
}

static double functor(const Set &s, long k, const coal::DistanceRequest &req, coal::DistanceResult &res)
{
    double sum = 0.0;
    for (int j = 0; j < s.m; ++j) {
        const size_t i = (size_t)(k * s.m + j);
        res.clear();
        sum += (*s.fn[s.g(k, j)])(s.ta[i], s.tb[i], req, res);
    }
    return sum;
}

int main(int argc, char **argv)
{
    if (argc < 3) fail("usage: coal_bench check DIR | coal_bench time DIR [repeats] [target_us] [set,...]");
    const std::string mode = argv[1];
    const coal::DistanceRequest req, tight = tight_request();
    coal::DistanceResult res;
    if (mode == "check") {
        for (const Set &s : read_sets(argv[2]))
            for (const coal::DistanceRequest *r : {&req, &tight}) {
                std::vector<double> d((size_t)POOL * s.m);
                for (long k = 0; k < POOL; ++k)
                    for (int j = 0; j < s.m; ++j) {
                        const size_t i = (size_t)(k * s.m + j), g = s.g(k, j);
                        res.clear();
                        d[i] = coal::distance(s.ga[g].get(), s.ta[i], s.gb[g].get(), s.tb[i], *r, res);
                    }
                const std::string file = s.name + (r == &req ? ".coal.bin" : ".coal-tight.bin");
                std::ofstream out(std::string(argv[2]) + "/" + file, std::ios::binary);
                out.write(reinterpret_cast<const char *>(d.data()), (std::streamsize)(d.size() * sizeof(double)));
                if (!out) fail("cannot write " + file);
            }
        return 0;
    }
    if (mode != "time") fail("mode must be check or time");
    const char *dir = bench_args(argc - 1, argv + 1);
    const std::vector<Set> sets = read_sets(dir);
    double s_ = 0.0;
    for (const Set &s : sets) {
        BENCH("coal", s.name.c_str(), s_ = query(s, k, req, res), s_);
        BENCH("coal-functor", s.name.c_str(), s_ = functor(s, k, req, res), s_);
        BENCH("coal-tight", s.name.c_str(), s_ = functor(s, k, tight, res), s_);
    }
    return 0;
}
