// The fused control step (module toolkit.compiled._fused_step): one call per evaluation of
// a task-priority controller, on Pinocchio's own C++ (fused/step.hpp).
//
// The boundary (toolkit/compiled/fused.py builds the step and calls it):
//
//   make(model, data, spec) -> step        a pin.Model and the state's pin.Data (taken by
//                                          reference: the caller keeps both alive) and the
//                                          controller's constants (fused_plan.py, plan)
//   evaluate(step, t, q, qd, desired)      (x, q, qd): the command and read-only copies of
//                                          the state; or an int status where the Python
//                                          path must run (fused/priority.hpp, Status)
//   make_distances(model, spec) -> query   a scene's pairs (fused_plan.py, distances_plan)
//   distances(query, data)                 (d of every link–obstacle pair, d of every self
//                                          pair) at the kinematics in the pin.Data, for the
//                                          monitor (fused/distances.hpp); or an int status
//
// It reads only what it can read exactly: q, q̇ (and a given sample of the path) must be
// one-dimensional float64 ndarrays in native byte order, C-contiguous and aligned, with n
// finite entries within ±bound, and t a Python float; anything else (a list, another dtype
// or byte order, a strided view, a NaN) is NOT_TAKEN, and the Python path converts or
// refuses it as it does for every caller. Nothing here raises on numbers.
//
// Built by setup.py with the pin wheel's headers and library, Eigen from cmeel-eigen,
// boost.python only to take the pin.Model and pin.Data out of their Python objects. No FMA
// (-ffp-contract=off): each formula is the reference's, in its order where it matters.
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>

#include <boost/python.hpp>
#include <pinocchio/config.hpp>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "fused/distances.hpp"
#include "fused/step.hpp"

namespace bp = boost::python;
namespace pin = pinocchio;

// The interface version: toolkit/compiled/fused.py refuses a build with another one.
static const int ABI = 3;
static const char *const CAPSULE = "toolkit.compiled._fused_step.Step";
static const char *const DISTANCES = "toolkit.compiled._fused_step.Distances";

namespace {

// The Python objects a step or a query reads by reference (the model and data, geometry
// models and data), kept alive as long as it.
struct Keeper {
  std::vector<PyObject *> kept;
  void keep(PyObject *object) {
    Py_INCREF(object);
    kept.push_back(object);
  }
  Keeper() = default;
  Keeper(const Keeper &) = delete;
  Keeper &operator=(const Keeper &) = delete;
  ~Keeper() {
    for (PyObject *object : kept) Py_DECREF(object);
  }
};

struct Owned : Keeper {
  fused::Step step;
  double bound = 1e6;  // MAX_STATE of toolkit/kinematics/state_cache.py
};

template <class T>
T *extract_ref(PyObject *object, const char *what, const char *type = nullptr) {
  try {
    bp::extract<T &> found{bp::object(bp::handle<>(bp::borrowed(object)))};
    if (found.check()) return &found();
  } catch (const bp::error_already_set &) {
    PyErr_Clear();
  }
  PyErr_Format(PyExc_TypeError, "make: %s is not a %s", what,
               type ? type : (what[0] == 'm' ? "pinocchio.Model" : "pinocchio.Data"));
  return nullptr;
}

// n doubles of a sequence into out; false with a ValueError otherwise.
bool doubles(PyObject *sequence, Py_ssize_t n, double *out, const char *what) {
  PyObject *fast = PySequence_Fast(sequence, what);
  if (!fast) return false;
  if (PySequence_Fast_GET_SIZE(fast) != n) {
    PyErr_Format(PyExc_ValueError, "make: %s must have %zd numbers", what, n);
    Py_DECREF(fast);
    return false;
  }
  for (Py_ssize_t i = 0; i < n; i++) {
    out[i] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(fast, i));
    if (out[i] == -1.0 && PyErr_Occurred()) {
      Py_DECREF(fast);
      return false;
    }
  }
  Py_DECREF(fast);
  return true;
}

// Each item of a sequence (named `what`) as `width` doubles, handed to take(row) in order;
// false with an exception where an item is not such numbers (named `item`) or take refuses
// it (take sets the exception).
template <class Take>
bool each_row(PyObject *sequence, Py_ssize_t width, const char *what, const char *item,
              Take &&take) {
  PyObject *fast = PySequence_Fast(sequence, what);
  if (!fast) return false;
  std::vector<double> row(static_cast<std::size_t>(width));
  bool ok = true;
  for (Py_ssize_t k = 0; ok && k < PySequence_Fast_GET_SIZE(fast); k++)
    ok = doubles(PySequence_Fast_GET_ITEM(fast, k), width, row.data(), item) && take(row.data());
  Py_DECREF(fast);
  return ok;
}

// n integers of a sequence into out, each in [0, limit); false with an exception otherwise.
bool indices(PyObject *sequence, Py_ssize_t n, long limit, std::vector<long> &out,
             const char *what) {
  PyObject *fast = PySequence_Fast(sequence, what);
  if (!fast) return false;
  if (n >= 0 && PySequence_Fast_GET_SIZE(fast) != n) {
    PyErr_Format(PyExc_ValueError, "make: %s must have %zd entries", what, n);
    Py_DECREF(fast);
    return false;
  }
  out.clear();
  for (Py_ssize_t i = 0; i < PySequence_Fast_GET_SIZE(fast); i++) {
    const long value = PyLong_AsLong(PySequence_Fast_GET_ITEM(fast, i));
    if (value == -1 && PyErr_Occurred()) {
      Py_DECREF(fast);
      return false;
    }
    if (value < 0 || value >= limit) {
      PyErr_Format(PyExc_ValueError, "make: an entry of %s is outside [0, %ld)", what, limit);
      Py_DECREF(fast);
      return false;
    }
    out.push_back(value);
  }
  Py_DECREF(fast);
  return true;
}

// A THESIS payload: (midpoint frames, their joints, obstacles), each obstacle
// (circle, c_x, c_y, r₀₀, r₀₁, r₁₀, r₁₁, 2/L, 2/H) or (1, c_x, c_y, 1/r², 0, …).
bool thesis_payload(PyObject *payload, const pin::Model &model, fused::ThesisObstacle &out) {
  PyObject *oframes, *oparents, *oobstacles;
  if (!PyArg_ParseTuple(payload, "OOO", &oframes, &oparents, &oobstacles)) return false;
  std::vector<long> frames, parents;
  if (!indices(oframes, -1, static_cast<long>(model.frames.size()), frames, "midpoint frames") ||
      !indices(oparents, static_cast<Py_ssize_t>(frames.size()), model.njoints, parents,
               "midpoint joints"))
    return false;
  for (std::size_t i = 0; i < frames.size(); i++) {
    out.frames.push_back(static_cast<pin::FrameIndex>(frames[i]));
    out.parents.push_back(static_cast<int>(parents[i]));
  }
  const bool read = each_row(oobstacles, 9, "obstacles", "a thesis obstacle",
                             [&](const double *row) {
    fused::Contour c;
    c.circle = row[0] != 0.0;
    c.cx = row[1];
    c.cy = row[2];
    if (c.circle) {
      c.inverse_r2 = row[3];
    } else {
      c.r00 = row[3];
      c.r01 = row[4];
      c.r10 = row[5];
      c.r11 = row[6];
      c.hx = row[7];
      c.hy = row[8];
    }
    out.contours.push_back(c);
    return true;
  });
  if (!read) return false;
  out.resize();
  return true;
}

// A geometry model and geometry data of it, of the arm's model; null with an exception.
bool geometry_pair(PyObject *ogeometry, PyObject *ogdata, const pin::Model &model,
                   pin::GeometryModel *&geometry, pin::GeometryData *&gdata) {
  geometry =
      extract_ref<pin::GeometryModel>(ogeometry, "geometry model", "pinocchio.GeometryModel");
  if (!geometry) return false;
  gdata = extract_ref<pin::GeometryData>(ogdata, "geometry data", "pinocchio.GeometryData");
  if (!gdata) return false;
  const std::size_t count = geometry->collisionPairs.size();
  if (gdata->distanceResults.size() != count || gdata->oMg.size() != geometry->geometryObjects.size() ||
      gdata->distance_functors.size() != count) {
    PyErr_SetString(PyExc_ValueError, "make: the geometry data is not of the geometry model");
    return false;
  }
  for (const pin::GeometryObject &object : geometry->geometryObjects)
    if (object.parentJoint >= static_cast<pin::JointIndex>(model.njoints)) {
      PyErr_SetString(PyExc_ValueError, "make: the geometry model is not of the arm's model");
      return false;
    }
  return true;
}

// The self pairs of a CLEARANCE payload: (self geometry model, its geometry data, pairs),
// each pair (collision pair, capsule i, capsule j, joint i, joint j, bound i, bound j,
// s_ij, coplanar, crossing depth), as CollisionScene.self_pair_bounds gives them.
bool self_payload(PyObject *ogeometry, PyObject *ogdata, PyObject *opairs,
                  const pin::Model &model, Owned &owned, fused::Clearance &out) {
  pin::GeometryModel *geometry;
  pin::GeometryData *gdata;
  if (!geometry_pair(ogeometry, ogdata, model, geometry, gdata)) return false;
  const double count = static_cast<double>(geometry->collisionPairs.size());
  const double objects = static_cast<double>(geometry->geometryObjects.size());
  const bool read = each_row(opairs, 10, "self pairs", "a self pair", [&](const double *row) {
    const double joints = static_cast<double>(model.njoints);
    if (!(row[0] >= 0.0 && row[0] < count) || !(row[1] >= 0.0 && row[1] < objects) ||
        !(row[2] >= 0.0 && row[2] < objects) || row[1] == row[2] ||
        !(row[3] >= 0.0 && row[3] < joints) || !(row[4] >= 0.0 && row[4] < joints) ||
        !(row[7] > 0.0)) {
      PyErr_SetString(PyExc_ValueError, "make: a self pair outside the models");
      return false;
    }
    const pin::CollisionPair &pair = geometry->collisionPairs[static_cast<std::size_t>(row[0])];
    if (static_cast<double>(pair.first) != row[1] || static_cast<double>(pair.second) != row[2]) {
      PyErr_SetString(PyExc_ValueError, "make: a self pair is not its collision pair");
      return false;
    }
    fused::SelfPair p;
    p.pair = static_cast<pin::PairIndex>(row[0]);
    p.first = static_cast<int>(row[1]);
    p.second = static_cast<int>(row[2]);
    p.joint_i = static_cast<int>(row[3]);
    p.joint_j = static_cast<int>(row[4]);
    p.bound_i = row[5];
    p.bound_j = row[6];
    p.reach = std::min(out.influence, row[7]);
    p.coplanar = row[8] != 0.0;
    p.crossing = row[9];
    out.self_pairs.push_back(p);
    return true;
  });
  if (!read) return false;
  out.self_geometry = geometry;
  out.self_data = gdata;
  owned.keep(ogeometry);
  owned.keep(ogdata);
  return true;
}

// A CLEARANCE payload: (geometry model, geometry data, d₀, pairs[, self geometry model, its
// geometry data, self pairs]), each pair (collision pair, the link's joint, its bound,
// obstacle c_x, c_y, its bound), the self pairs those of self_payload.
bool clearance_payload(PyObject *payload, const pin::Model &model, Owned &owned,
                       fused::Clearance &out) {
  PyObject *ogeometry, *ogdata, *opairs, *oself = nullptr, *oself_data = nullptr,
                                         *oself_pairs = nullptr;
  double influence;
  if (!PyArg_ParseTuple(payload, "OOdO|OOO", &ogeometry, &ogdata, &influence, &opairs, &oself,
                        &oself_data, &oself_pairs))
    return false;
  if (oself && !oself_pairs) {
    PyErr_SetString(PyExc_ValueError, "make: the self pairs need their geometry model and data");
    return false;
  }
  pin::GeometryModel *geometry;
  pin::GeometryData *gdata;
  if (!geometry_pair(ogeometry, ogdata, model, geometry, gdata)) return false;
  const std::size_t count = geometry->collisionPairs.size();
  if (!(influence > 0.0)) {
    PyErr_SetString(PyExc_ValueError, "make: the influence distance must be positive");
    return false;
  }
  out.geometry = geometry;
  out.geometry_data = gdata;
  out.influence = influence;
  const bool read = each_row(opairs, 6, "pairs", "a clearance pair", [&](const double *row) {
    if (!(row[0] >= 0.0 && row[0] < static_cast<double>(count)) ||
        !(row[1] >= 0.0 && row[1] < static_cast<double>(model.njoints))) {
      PyErr_SetString(PyExc_ValueError, "make: a clearance pair outside the models");
      return false;
    }
    fused::ClearancePair p;
    p.pair = static_cast<pin::PairIndex>(row[0]);
    p.joint = static_cast<int>(row[1]);
    p.link_bound = row[2];
    p.cx = row[3];
    p.cy = row[4];
    p.bound = row[5];
    out.pairs.push_back(p);
    return true;
  });
  if (!read) return false;
  owned.keep(ogeometry);
  owned.keep(ogdata);
  if (oself && !self_payload(oself, oself_data, oself_pairs, model, owned, out)) return false;
  out.prepare();
  return true;
}

// The HQP's payload: (tolerance, max_entry, posture, clearance, bounds), clearance None or
// (γ, d_s, a CLEARANCE payload with d₀ = watch), bounds None or (q_min, q_max, γ_q, q̇_max
// or None).
bool hqp_payload(PyObject *payload, const pin::Model &model, Owned &owned, fused::HQP &out) {
  PyObject *oclearance, *obounds;
  int posture;
  if (!PyArg_ParseTuple(payload, "ddpOO", &out.tolerance, &out.max_entry, &posture, &oclearance,
                        &obounds))
    return false;
  out.on = true;
  out.posture = posture != 0;
  if (oclearance != Py_None) {
    PyObject *opairs;
    if (!PyArg_ParseTuple(oclearance, "ddO", &out.gamma, &out.d_safe, &opairs)) return false;
    if (!clearance_payload(opairs, model, owned, out.clearance)) return false;
    out.clearance_on = true;
  }
  if (obounds != Py_None) {
    PyObject *olower, *oupper, *ospeed;
    if (!PyArg_ParseTuple(obounds, "OOdO", &olower, &oupper, &out.bounds_gamma, &ospeed))
      return false;
    const int n = model.nv;
    out.lower.assign(n, 0.0);
    out.upper.assign(n, 0.0);
    if (!doubles(olower, n, out.lower.data(), "q_min") ||
        !doubles(oupper, n, out.upper.data(), "q_max"))
      return false;
    if (ospeed != Py_None) {
      out.speed.assign(n, 0.0);
      if (!doubles(ospeed, n, out.speed.data(), "speed limits")) return false;
    }
    out.bounds_on = true;
  }
  return true;
}

void destroy(PyObject *capsule) {
  delete static_cast<Owned *>(PyCapsule_GetPointer(capsule, CAPSULE));
}

// A scene's distance query and the Python objects it reads by reference (the model, the
// geometry models and the query's own geometry data).
struct OwnedDistances : Keeper {
  fused::SceneDistances query;
};

void destroy_distances(PyObject *capsule) {
  delete static_cast<OwnedDistances *>(PyCapsule_GetPointer(capsule, DISTANCES));
}

// The geometry ids of a list, each once, in the order they first come.
void add_once(std::vector<int> &ids, int id) {
  if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
}

// The vector at `object` when it is exactly what the step reads, else null.
const double *readable(PyObject *object, npy_intp n) {
  if (!PyArray_CheckExact(object)) return nullptr;
  PyArrayObject *array = reinterpret_cast<PyArrayObject *>(object);
  if (PyArray_TYPE(array) != NPY_DOUBLE || PyArray_NDIM(array) != 1 ||
      PyArray_DIM(array, 0) != n || !PyArray_ISNOTSWAPPED(array) ||
      !PyArray_IS_C_CONTIGUOUS(array) || !PyArray_ISALIGNED(array))
    return nullptr;
  return static_cast<const double *>(PyArray_DATA(array));
}

bool within(const double *values, npy_intp n, double bound) {
  for (npy_intp i = 0; i < n; i++)
    if (!(std::fabs(values[i]) <= bound)) return false;  // NaN compares false
  return true;
}

PyObject *read_only_copy(const Eigen::VectorXd &values) {
  npy_intp dims[1] = {values.size()};
  PyObject *out = PyArray_SimpleNew(1, dims, NPY_DOUBLE);
  if (!out) return nullptr;
  std::copy_n(values.data(), values.size(),
              static_cast<double *>(PyArray_DATA(reinterpret_cast<PyArrayObject *>(out))));
  PyArray_CLEARFLAGS(reinterpret_cast<PyArrayObject *>(out), NPY_ARRAY_WRITEABLE);
  return out;
}

}  // namespace

// spec = (level, tip_frame, basis (6, row-major 3×2), normal (3), (K, c1, c2),
//         line: None or (x0, y0, x1, y1, T, law, ramp), potential_gain,
//         terms: ((kind, gain, payload), ...) with the payload None (MANIPULABILITY),
//         q_max (JOINT_LIMITS), or that of thesis_payload (THESIS), clearance_payload
//         (CLEARANCE, with self_payload's self pairs), dissipations (k_D, ...), gravity,
//         (rcond, epsilon, max_damping, condition), bound[, hqp]) with hqp that of
//         hqp_payload (the hierarchical QP's velocity step) or None
static PyObject *make_step(PyObject *args) {
  PyObject *omodel, *odata, *spec;
  if (!PyArg_ParseTuple(args, "OOO!", &omodel, &odata, &PyTuple_Type, &spec)) return nullptr;
  pin::Model *model = extract_ref<pin::Model>(omodel, "model");
  if (!model) return nullptr;
  pin::Data *data = extract_ref<pin::Data>(odata, "data");
  if (!data) return nullptr;
  int level, tip_frame, gravity;
  PyObject *obasis, *onormal, *ogains, *oline, *oterms, *odiss, *osettings, *ohqp = Py_None;
  double potential_gain, bound;
  if (!PyArg_ParseTuple(spec, "iiOOOOdOOiOd|O", &level, &tip_frame, &obasis, &onormal, &ogains,
                        &oline, &potential_gain, &oterms, &odiss, &gravity, &osettings, &bound,
                        &ohqp))
    return nullptr;
  if (model->nq != model->nv || tip_frame < 0 ||
      tip_frame >= static_cast<int>(model->frames.size())) {
    PyErr_SetString(PyExc_ValueError, "make: the model needs nq = nv and a tip frame it has");
    return nullptr;
  }
  auto owned = std::make_unique<Owned>();
  // The model and the data are read by reference: kept alive as long as the step.
  owned->keep(omodel);
  owned->keep(odata);
  fused::Step &s = owned->step;
  s.model = model;
  s.data = data;
  s.level = level;
  s.tip_frame = static_cast<pin::FrameIndex>(tip_frame);
  s.gravity = gravity != 0;
  s.potential_gain = potential_gain;
  owned->bound = bound;
  double basis[6], normal[3], gains[3], settings[4];
  if (!doubles(obasis, 6, basis, "basis") || !doubles(onormal, 3, normal, "normal") ||
      !doubles(ogains, 3, gains, "gains") || !doubles(osettings, 4, settings, "settings"))
    return nullptr;
  for (int i = 0; i < 3; i++) {
    s.plane.basis(i, 0) = basis[2 * i];
    s.plane.basis(i, 1) = basis[2 * i + 1];
    s.plane.normal[i] = normal[i];
  }
  s.K = gains[0];
  s.c1 = gains[1];
  s.c2 = gains[2];
  s.settings.rcond = settings[0];
  s.settings.epsilon = settings[1];
  s.settings.max_damping = settings[2];
  s.settings.condition = settings[3];
  if (oline != Py_None) {
    double line[7];
    if (!doubles(oline, 7, line, "line")) return nullptr;
    s.has_line = true;
    s.line.start[0] = line[0];
    s.line.start[1] = line[1];
    s.line.end[0] = line[2];
    s.line.end[1] = line[3];
    s.line.duration = line[4];
    s.line.law = static_cast<int>(line[5]);
    s.line.ramp = line[6];
  }
  const int n = model->nv;
  PyObject *terms = PySequence_Fast(oterms, "terms");
  if (!terms) return nullptr;
  for (Py_ssize_t i = 0; i < PySequence_Fast_GET_SIZE(terms); i++) {
    PyObject *item = PySequence_Fast_GET_ITEM(terms, i);
    fused::Term term;
    PyObject *opayload;
    if (!PyArg_ParseTuple(item, "idO", &term.kind, &term.gain, &opayload)) {
      Py_DECREF(terms);
      return nullptr;
    }
    if (term.kind == fused::Term::JOINT_LIMITS) {
      term.q_max.assign(n, 0.0);
      if (!doubles(opayload, n, term.q_max.data(), "q_max")) {
        Py_DECREF(terms);
        return nullptr;
      }
    } else if (term.kind == fused::Term::THESIS) {
      if (!thesis_payload(opayload, *model, term.thesis)) {
        Py_DECREF(terms);
        return nullptr;
      }
    } else if (term.kind == fused::Term::CLEARANCE) {
      if (!clearance_payload(opayload, *model, *owned, term.clearance)) {
        Py_DECREF(terms);
        return nullptr;
      }
    } else if (term.kind != fused::Term::MANIPULABILITY) {
      Py_DECREF(terms);
      PyErr_Format(PyExc_ValueError, "make: unknown potential kind %d", term.kind);
      return nullptr;
    }
    s.terms.push_back(term);
  }
  Py_DECREF(terms);
  PyObject *diss = PySequence_Fast(odiss, "dissipations");
  if (!diss) return nullptr;
  for (Py_ssize_t i = 0; i < PySequence_Fast_GET_SIZE(diss); i++) {
    const double kd = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(diss, i));
    if (kd == -1.0 && PyErr_Occurred()) {
      Py_DECREF(diss);
      return nullptr;
    }
    s.dissipations.push_back(kd);
  }
  Py_DECREF(diss);
  if (ohqp != Py_None) {
    if (level != fused::VELOCITY) {
      PyErr_SetString(PyExc_ValueError, "make: the HQP's step is fused at velocity level only");
      return nullptr;
    }
    if (!hqp_payload(ohqp, *model, *owned, s.hqp)) return nullptr;
  }
  s.resize(n);
  PyObject *capsule = PyCapsule_New(owned.get(), CAPSULE, destroy);
  if (capsule) owned.release();
  return capsule;
}

// A maker called from Python: a C++ exception (an allocation, Pinocchio's checks) becomes a
// Python error.
template <PyObject *(*Make)(PyObject *)>
PyObject *guarded(PyObject *, PyObject *args) {
  try {
    return Make(args);
  } catch (const std::exception &error) {
    PyErr_Format(PyExc_RuntimeError, "make: %s", error.what());
    return nullptr;
  }
}

// spec = (normal (3), geometry model, its geometry data, L · O (its first collision pairs,
//         link-major), self geometry model, its geometry data, self pairs: ((collision pair,
//         coplanar, crossing depth), ...) as CollisionScene.self_pair_bounds gives them)
static PyObject *make_distances_of(PyObject *args) {
  PyObject *omodel, *spec;
  if (!PyArg_ParseTuple(args, "OO!", &omodel, &PyTuple_Type, &spec)) return nullptr;
  pin::Model *model = extract_ref<pin::Model>(omodel, "model");
  if (!model) return nullptr;
  PyObject *onormal, *ogeometry, *ogdata, *oself, *oself_data, *oself_pairs;
  Py_ssize_t count;
  if (!PyArg_ParseTuple(spec, "OOOnOOO", &onormal, &ogeometry, &ogdata, &count, &oself,
                        &oself_data, &oself_pairs))
    return nullptr;
  auto owned = std::make_unique<OwnedDistances>();
  fused::SceneDistances &s = owned->query;
  s.model = model;
  owned->keep(omodel);
  double normal[3];
  if (!doubles(onormal, 3, normal, "normal")) return nullptr;
  s.normal = Eigen::Vector3d(normal[0], normal[1], normal[2]);
  pin::GeometryModel *geometry;
  pin::GeometryData *gdata;
  if (!geometry_pair(ogeometry, ogdata, *model, geometry, gdata)) return nullptr;
  if (count < 0 || static_cast<std::size_t>(count) > geometry->collisionPairs.size()) {
    PyErr_SetString(PyExc_ValueError, "make: more obstacle pairs than collision pairs");
    return nullptr;
  }
  s.geometry = geometry;
  s.geometry_data = gdata;
  s.obstacle_pairs = static_cast<std::size_t>(count);
  for (std::size_t k = 0; k < s.obstacle_pairs; k++)
    add_once(s.capsules, static_cast<int>(geometry->collisionPairs[k].first));
  owned->keep(ogeometry);
  owned->keep(ogdata);
  pin::GeometryModel *own;
  pin::GeometryData *own_data;
  if (!geometry_pair(oself, oself_data, *model, own, own_data)) return nullptr;
  s.self_geometry = own;
  s.self_data = own_data;
  owned->keep(oself);
  owned->keep(oself_data);
  const bool read = each_row(oself_pairs, 3, "self pairs", "a self pair", [&](const double *row) {
    if (!(row[0] >= 0.0 && row[0] < static_cast<double>(own->collisionPairs.size()))) {
      PyErr_SetString(PyExc_ValueError, "make: a self pair outside the self geometry model");
      return false;
    }
    fused::CheckedSelfPair p;
    p.pair = static_cast<pin::PairIndex>(row[0]);
    p.coplanar = row[1] != 0.0;
    p.crossing = row[2];
    const pin::CollisionPair &pair = own->collisionPairs[p.pair];
    add_once(s.self_capsules, static_cast<int>(pair.first));
    add_once(s.self_capsules, static_cast<int>(pair.second));
    s.self_pairs.push_back(p);
    return true;
  });
  if (!read) return nullptr;
  PyObject *capsule = PyCapsule_New(owned.get(), DISTANCES, destroy_distances);
  if (capsule) owned.release();
  return capsule;
}

// The object a call works on: the capsule `name` in args[0] of a call with `count`
// arguments; null with a TypeError (the call's `usage`) or the capsule's error otherwise.
template <class T>
T *called_on(const char *name, PyObject *const *args, Py_ssize_t nargs, Py_ssize_t count,
             const char *usage) {
  if (nargs != count) {
    PyErr_SetString(PyExc_TypeError, usage);
    return nullptr;
  }
  return static_cast<T *>(PyCapsule_GetPointer(args[0], name));
}

static PyObject *distances(PyObject *, PyObject *const *args, Py_ssize_t nargs) {
  auto *owned = called_on<OwnedDistances>(DISTANCES, args, nargs, 2, "distances(query, data)");
  if (!owned) return nullptr;
  fused::SceneDistances &s = owned->query;
  pin::Data *data = extract_ref<pin::Data>(args[1], "data");
  if (!data || data->oMi.size() != static_cast<std::size_t>(s.model->njoints)) {
    PyErr_Clear();  // not data of the model: the Python path says so
    return PyLong_FromLong(fused::NOT_TAKEN);
  }
  npy_intp dims[1] = {static_cast<npy_intp>(s.obstacle_pairs)};
  npy_intp self_dims[1] = {static_cast<npy_intp>(s.self_pairs.size())};
  PyObject *obstacle = PyArray_SimpleNew(1, dims, NPY_DOUBLE);
  if (!obstacle) return nullptr;
  PyObject *own = PyArray_SimpleNew(1, self_dims, NPY_DOUBLE);
  if (!own) {
    Py_DECREF(obstacle);
    return nullptr;
  }
  fused::Status status;
  try {
    status = s.compute(
        *data, static_cast<double *>(PyArray_DATA(reinterpret_cast<PyArrayObject *>(obstacle))),
        static_cast<double *>(PyArray_DATA(reinterpret_cast<PyArrayObject *>(own))));
  } catch (const std::exception &) {
    status = fused::NOT_TAKEN;
  }
  if (status != fused::SOLVED) {
    Py_DECREF(obstacle);
    Py_DECREF(own);
    return PyLong_FromLong(status);
  }
  return Py_BuildValue("NN", obstacle, own);
}

static PyObject *evaluate(PyObject *, PyObject *const *args, Py_ssize_t nargs) {
  auto *owned = called_on<Owned>(CAPSULE, args, nargs, 5, "evaluate(step, t, q, qd, desired)");
  if (!owned) return nullptr;
  fused::Step &s = owned->step;
  const npy_intp n = s.n;
  if (!PyFloat_Check(args[1])) return PyLong_FromLong(fused::NOT_TAKEN);
  const double t = PyFloat_AS_DOUBLE(args[1]);
  const double *q = readable(args[2], n);
  const double *qd = args[3] == Py_None ? nullptr : readable(args[3], n);
  const double *desired = nullptr;
  if (args[4] != Py_None) {
    desired = readable(args[4], 6);
    if (!desired) return PyLong_FromLong(fused::NOT_TAKEN);
  } else if (!s.has_line) {
    return PyLong_FromLong(fused::NOT_TAKEN);
  }
  if (!q || (args[3] != Py_None && !qd) || !within(q, n, owned->bound) ||
      (qd && !within(qd, n, owned->bound)))
    return PyLong_FromLong(fused::NOT_TAKEN);
  std::copy_n(q, n, s.q.data());
  if (qd)
    std::copy_n(qd, n, s.qd.data());
  else
    s.qd.setZero();
  npy_intp dims[1] = {n};
  PyObject *x = PyArray_SimpleNew(1, dims, NPY_DOUBLE);
  if (!x) return nullptr;
  fused::Status status;
  try {  // a C++ exception must not cross into Python: the Python path runs and raises
    status = s.evaluate(t, desired,
                        static_cast<double *>(PyArray_DATA(reinterpret_cast<PyArrayObject *>(x))));
  } catch (const std::exception &) {
    status = fused::NOT_TAKEN;
  }
  if (status != fused::SOLVED) {
    Py_DECREF(x);
    return PyLong_FromLong(status);
  }
  PyObject *qc = read_only_copy(s.q);
  PyObject *qdc = qc ? read_only_copy(s.qd) : nullptr;
  if (!qdc) {
    Py_DECREF(x);
    Py_XDECREF(qc);
    return nullptr;
  }
  return Py_BuildValue("NNN", x, qc, qdc);
}

static PyMethodDef methods[] = {
    {"make", guarded<make_step>, METH_VARARGS,
     "make(model, data, spec) -> step: the fused step of a controller."},
    {"evaluate", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(evaluate)),
     METH_FASTCALL, "evaluate(step, t, q, qd, desired) -> (x, q, qd), or an int status."},
    {"make_distances", guarded<make_distances_of>, METH_VARARGS,
     "make_distances(model, spec) -> query: a scene's distances for the monitor."},
    {"distances", reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(distances)),
     METH_FASTCALL,
     "distances(query, data) -> (obstacle pairs' d, self pairs' d), or an int status."},
    {nullptr, nullptr, 0, nullptr}};

static PyModuleDef module = {PyModuleDef_HEAD_INIT, "_fused_step",
                             "The fused control step on Pinocchio's C++ (fused_step.cpp).", -1,
                             methods};

PyMODINIT_FUNC PyInit__fused_step(void) {
  import_array();
  PyObject *m = PyModule_Create(&module);
  if (!m) return nullptr;
  if (PyModule_AddIntConstant(m, "ABI", ABI) < 0 ||
      PyModule_AddStringConstant(m, "PINOCCHIO_VERSION", PINOCCHIO_VERSION) < 0 ||
      PyModule_AddIntConstant(m, "SOLVED", fused::SOLVED) < 0) {
    Py_DECREF(m);
    return nullptr;
  }
  return m;
}
