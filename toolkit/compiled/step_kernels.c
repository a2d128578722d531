/*
 * The compiled kernels of the control step (module toolkit.compiled._step_kernels).
 *
 * Each function computes what a numpy reference elsewhere in the package computes, with the
 * same formulas in loops instead of temporary arrays; the references are named in
 * toolkit/compiled/step_kernels.pyi and the tests hold every kernel to its reference to
 * 1e-10 (tests/test_compiled.py). A kernel never raises on numbers: where the reference
 * takes another branch (a near-singular matrix, a non-finite entry, a state outside a
 * domain) it returns a status or a flag and the caller runs the reference. Arguments are
 * converted to C-contiguous, aligned float64 (int64, bool) arrays and their shapes are
 * checked: a wrong shape is a ValueError, never a read out of bounds; an array in the other
 * byte order is a TypeError, never read (see as_array).
 *
 * Planar conventions (toolkit/kinematics/planar_jacobians.py): v (2, n) and w (n,) are the
 * in-plane linear and normal angular parts of the world joint Jacobian, so the Jacobian of
 * a plane point p has columns v_j + w_j (-p2, p1) for the joints that move it.
 *
 * Compiled with the platform's C compiler by setuptools (setup.py), without fast-math:
 * every operation is the IEEE one of the numpy reference, only summed in another order.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <math.h>

#include "shared/step_math.h" /* the arithmetic the fused step shares */

/* The interface version: toolkit/compiled/switch.py refuses a build whose ABI differs (an
 * extension built from older source), and runs the numpy path with one warning. Raise it
 * whenever a kernel is added or changes its arguments or results. */
#define ABI 4

/* Statuses of two_level_exact (those of shared/step_math.h). */
#define SOLVED STEP_SOLVED
#define NOT_CLOSED_FORM STEP_NOT_CLOSED_FORM
#define NOT_FINITE STEP_NOT_FINITE
#define DAMPED STEP_DAMPED

/* ---- argument handling ------------------------------------------------------------- */

/* A C-contiguous, aligned array of `type` in native byte order with `ndim` dimensions (a new
 * reference), or NULL with an exception set. An array in the other byte order (what np.load,
 * HDF5 and MATLAB files give) is refused with a TypeError, never read: the Python side
 * normalises every array where it enters the library (toolkit/arrays.py), so one reaching a
 * kernel is a path that skipped it. Anything else numpy converts by a safe cast (a copy when
 * the layout or type differs) or refuses (ValueError). */
static PyArrayObject *as_array(PyObject *object, int type, int ndim, const char *name) {
    if (PyArray_Check(object) && !PyArray_ISNOTSWAPPED((PyArrayObject *)object)) {
        PyErr_Format(PyExc_TypeError,
                     "%s is not in native byte order: convert it with toolkit.arrays.floats "
                     "(float64, native order, C-contiguous) first", name);
        return NULL;
    }
    PyArrayObject *array = (PyArrayObject *)PyArray_FROMANY(
        object, type, ndim, ndim, NPY_ARRAY_IN_ARRAY | NPY_ARRAY_NOTSWAPPED);
    if (array == NULL) {
        PyErr_Format(PyExc_ValueError, "%s must be a %d-D numeric array", name, ndim);
    }
    return array;
}

/* Whether dimension `axis` of `array` has `size` entries (ValueError otherwise). */
static int has_size(PyArrayObject *array, int axis, npy_intp size, const char *name) {
    if (PyArray_DIM(array, axis) != size) {
        PyErr_Format(PyExc_ValueError, "%s: axis %d has %zd entries, expected %zd", name, axis,
                     (Py_ssize_t)PyArray_DIM(array, axis), (Py_ssize_t)size);
        return 0;
    }
    return 1;
}

static PyArrayObject *new_array(int ndim, npy_intp *dims, int zeros) {
    return (PyArrayObject *)(zeros ? PyArray_ZEROS(ndim, dims, NPY_DOUBLE, 0)
                                   : PyArray_EMPTY(ndim, dims, NPY_DOUBLE, 0));
}

#define D(array) ((double *)PyArray_DATA(array))
#define I64(array) ((npy_int64 *)PyArray_DATA(array))
#define B(array) ((npy_bool *)PyArray_DATA(array))

/* Release up to eight arrays (NULL allowed). */
static void release(PyArrayObject *a, PyArrayObject *b, PyArrayObject *c, PyArrayObject *d,
                    PyArrayObject *e, PyArrayObject *f, PyArrayObject *g, PyArrayObject *h) {
    Py_XDECREF(a); Py_XDECREF(b); Py_XDECREF(c); Py_XDECREF(d);
    Py_XDECREF(e); Py_XDECREF(f); Py_XDECREF(g); Py_XDECREF(h);
}

/* ---- the state vectors -------------------------------------------------------------- */

/* A read-only copy of a float64 vector of n entries each finite and within +-bound, or None
 * (anything else: the caller's general path converts it or says what is wrong). The vector
 * is read in place, so it must be a plain ndarray (not a subclass such as a masked array)
 * of doubles in native byte order, aligned; any stride. */
static PyObject *checked_copy(PyObject *self, PyObject *args) {
    PyObject *object;
    Py_ssize_t n;
    double bound;
    if (!PyArg_ParseTuple(args, "Ond", &object, &n, &bound)) return NULL;
    if (!PyArray_CheckExact(object)) Py_RETURN_NONE;
    PyArrayObject *given = (PyArrayObject *)object;
    if (PyArray_TYPE(given) != NPY_DOUBLE || !PyArray_ISNOTSWAPPED(given) ||
        !PyArray_ISALIGNED(given) || PyArray_NDIM(given) != 1 || PyArray_DIM(given, 0) != n)
        Py_RETURN_NONE;
    npy_intp dims[1] = {n};
    PyArrayObject *out = new_array(1, dims, 0);
    if (!out) return NULL;
    double *o = D(out);
    const char *data = PyArray_BYTES(given);
    npy_intp stride = PyArray_STRIDE(given, 0);
    for (npy_intp i = 0; i < n; i++) {
        double value = *(const double *)(data + i * stride);
        if (!(fabs(value) <= bound)) { /* NaN fails too */
            Py_DECREF(out);
            Py_RETURN_NONE;
        }
        o[i] = value;
    }
    PyArray_CLEARFLAGS(out, NPY_ARRAY_WRITEABLE);
    return (PyObject *)out;
}

/* ---- planar kinematics ------------------------------------------------------------- */

/* (v, w) checked: v (2, n), w (n,); n returned through `size`. */
static int motion(PyObject *ov, PyObject *ow, PyArrayObject **v, PyArrayObject **w,
                  npy_intp *size) {
    *v = as_array(ov, NPY_DOUBLE, 2, "v");
    *w = *v ? as_array(ow, NPY_DOUBLE, 1, "w") : NULL;
    if (!*w) return 0;
    *size = PyArray_DIM(*w, 0);
    return has_size(*v, 0, 2, "v") && has_size(*v, 1, *size, "v");
}

static PyObject *points_jacobians(PyObject *self, PyObject *args) {
    PyObject *ov, *ow, *op, *oparents;
    if (!PyArg_ParseTuple(args, "OOOO", &ov, &ow, &op, &oparents)) return NULL;
    PyArrayObject *v = NULL, *w = NULL, *points = NULL, *parents = NULL, *out = NULL;
    npy_intp n;
    if (!motion(ov, ow, &v, &w, &n)) goto fail;
    points = as_array(op, NPY_DOUBLE, 2, "points");
    parents = points ? as_array(oparents, NPY_INT64, 1, "parents") : NULL;
    if (!parents || !has_size(points, 1, 2, "points")) goto fail;
    npy_intp count = PyArray_DIM(points, 0);
    if (!has_size(parents, 0, count, "parents")) goto fail;
    npy_intp dims[3] = {count, 2, n};
    out = new_array(3, dims, 1);
    if (!out) goto fail;
    const double *vv = D(v), *ww = D(w), *pp = D(points);
    const npy_int64 *par = I64(parents);
    double *o = D(out);
    for (npy_intp i = 0; i < count; i++) {
        double px = pp[2 * i], py = pp[2 * i + 1];
        npy_intp top = par[i] < n ? (npy_intp)par[i] : n;
        for (npy_intp j = 0; j < top; j++) {
            o[(i * 2) * n + j] = vv[j] - py * ww[j];
            o[(i * 2 + 1) * n + j] = vv[n + j] + px * ww[j];
        }
    }
    release(v, w, points, parents, NULL, NULL, NULL, NULL);
    return (PyObject *)out;
fail:
    release(v, w, points, parents, out, NULL, NULL, NULL);
    return NULL;
}

/* (v, w, tip, J_tip, midpoints) of a state in one call, from the world joint Jacobian and the
 * tip's world position: the in-plane joint motion, the tip in plane coordinates, its Jacobian
 * (every joint moves it) and the link midpoints from the joint origins o_j = w_j (-v2, v1). */
static PyObject *planar_state(PyObject *self, PyObject *args) {
    PyObject *oj, *ob, *on, *ot;
    if (!PyArg_ParseTuple(args, "OOOO", &oj, &ob, &on, &ot)) return NULL;
    PyArrayObject *J = as_array(oj, NPY_DOUBLE, 2, "world_jacobian");
    PyArrayObject *basis = J ? as_array(ob, NPY_DOUBLE, 2, "basis") : NULL;
    PyArrayObject *normal = basis ? as_array(on, NPY_DOUBLE, 1, "normal") : NULL;
    PyArrayObject *tip_world = normal ? as_array(ot, NPY_DOUBLE, 1, "tip_world") : NULL;
    PyArrayObject *v = NULL, *w = NULL, *tip = NULL, *jac = NULL, *mid = NULL;
    if (!tip_world || !has_size(J, 0, 6, "world_jacobian") || !has_size(basis, 0, 3, "basis") ||
        !has_size(basis, 1, 2, "basis") || !has_size(normal, 0, 3, "normal") ||
        !has_size(tip_world, 0, 3, "tip_world")) goto fail;
    npy_intp n = PyArray_DIM(J, 1);
    npy_intp vd[2] = {2, n}, wd[1] = {n}, td[1] = {2}, md[2] = {n, 2};
    v = new_array(2, vd, 0);
    w = new_array(1, wd, 0);
    tip = new_array(1, td, 0);
    jac = new_array(2, vd, 0);
    mid = new_array(2, md, 0);
    if (!v || !w || !tip || !jac || !mid) goto fail;
    const double *j6 = D(J), *bs = D(basis), *nm = D(normal), *tw = D(tip_world);
    double *vv = D(v), *ww = D(w), *tp = D(tip), *jj = D(jac), *mm = D(mid);
    for (int row = 0; row < 2; row++) {
        tp[row] = bs[0 * 2 + row] * tw[0] + bs[1 * 2 + row] * tw[1] + bs[2 * 2 + row] * tw[2];
    }
    for (npy_intp j = 0; j < n; j++) {
        for (int row = 0; row < 2; row++) {
            vv[row * n + j] = bs[0 * 2 + row] * j6[0 * n + j] + bs[1 * 2 + row] * j6[1 * n + j] +
                              bs[2 * 2 + row] * j6[2 * n + j];
        }
        ww[j] = nm[0] * j6[3 * n + j] + nm[1] * j6[4 * n + j] + nm[2] * j6[5 * n + j];
        jj[j] = vv[j] - tp[1] * ww[j];
        jj[n + j] = vv[n + j] + tp[0] * ww[j];
    }
    for (npy_intp j = 0; j < n; j++) {
        double x0 = -ww[j] * vv[n + j], y0 = ww[j] * vv[j], x1, y1;
        if (j + 1 < n) {
            x1 = -ww[j + 1] * vv[n + j + 1];
            y1 = ww[j + 1] * vv[j + 1];
        } else {
            x1 = tp[0];
            y1 = tp[1];
        }
        mm[2 * j] = 0.5 * (x0 + x1);
        mm[2 * j + 1] = 0.5 * (y0 + y1);
    }
    release(J, basis, normal, tip_world, NULL, NULL, NULL, NULL);
    return Py_BuildValue("NNNNN", v, w, tip, jac, mid);
fail:
    release(J, basis, normal, tip_world, v, w, tip, jac);
    Py_XDECREF(mid);
    return NULL;
}

/* ---- the thesis's obstacle potential (5.12), (5.15) ---------------------------------- */

static PyObject *thesis_contours(PyObject *self, PyObject *args) {
    PyObject *op, *orc, *orot, *oih, *ocols, *occ, *oir2, *occols;
    Py_ssize_t obstacles;
    if (!PyArg_ParseTuple(args, "OOOOOOOOn", &op, &orc, &orot, &oih, &ocols, &occ, &oir2,
                          &occols, &obstacles)) return NULL;
    PyArrayObject *points = as_array(op, NPY_DOUBLE, 2, "points");
    PyArrayObject *rc = points ? as_array(orc, NPY_DOUBLE, 2, "rectangle_centers") : NULL;
    PyArrayObject *rot = rc ? as_array(orot, NPY_DOUBLE, 2, "rotations") : NULL;
    PyArrayObject *ih = rot ? as_array(oih, NPY_DOUBLE, 2, "inverse_half") : NULL;
    PyArrayObject *rcols = ih ? as_array(ocols, NPY_INT64, 1, "rectangle_columns") : NULL;
    PyArrayObject *cc = rcols ? as_array(occ, NPY_DOUBLE, 2, "circle_centers") : NULL;
    PyArrayObject *ir2 = cc ? as_array(oir2, NPY_DOUBLE, 1, "inverse_r2") : NULL;
    PyArrayObject *ccols = ir2 ? as_array(occols, NPY_INT64, 1, "circle_columns") : NULL;
    PyArrayObject *value = NULL, *gradient = NULL;
    if (!ccols) goto fail;
    npy_intp count = PyArray_DIM(points, 0), R = PyArray_DIM(rcols, 0), C = PyArray_DIM(ccols, 0);
    if (!has_size(points, 1, 2, "points") || !has_size(rc, 0, R, "rectangle_centers") ||
        !has_size(rc, 1, 2, "rectangle_centers") || !has_size(rot, 0, R, "rotations") ||
        !has_size(rot, 1, 4, "rotations") || !has_size(ih, 0, R, "inverse_half") ||
        !has_size(ih, 1, 2, "inverse_half") || !has_size(cc, 0, C, "circle_centers") ||
        !has_size(cc, 1, 2, "circle_centers") || !has_size(ir2, 0, C, "inverse_r2")) goto fail;
    for (npy_intp r = 0; r < R; r++) {
        if (I64(rcols)[r] < 0 || I64(rcols)[r] >= obstacles) goto columns;
    }
    for (npy_intp c = 0; c < C; c++) {
        if (I64(ccols)[c] < 0 || I64(ccols)[c] >= obstacles) goto columns;
    }
    npy_intp vd[2] = {count, obstacles}, gd[3] = {count, obstacles, 2};
    value = new_array(2, vd, 1);
    gradient = new_array(3, gd, 1);
    if (!value || !gradient) goto fail;
    const double *p = D(points), *centers = D(rc), *rr = D(rot), *half = D(ih);
    const double *circles = D(cc), *inverse_r2 = D(ir2);
    double *val = D(value), *grad = D(gradient);
    for (npy_intp i = 0; i < count; i++) {
        for (npy_intp r = 0; r < R; r++) {
            npy_intp at = i * obstacles + (npy_intp)I64(rcols)[r];
            rectangle_contour(p[2 * i] - centers[2 * r], p[2 * i + 1] - centers[2 * r + 1],
                              rr[4 * r], rr[4 * r + 1], rr[4 * r + 2], rr[4 * r + 3],
                              half[2 * r], half[2 * r + 1], &val[at], &grad[2 * at],
                              &grad[2 * at + 1]);
        }
        for (npy_intp c = 0; c < C; c++) {
            npy_intp at = i * obstacles + (npy_intp)I64(ccols)[c];
            circle_contour(p[2 * i] - circles[2 * c], p[2 * i + 1] - circles[2 * c + 1],
                           inverse_r2[c], &val[at], &grad[2 * at], &grad[2 * at + 1]);
        }
    }
    release(points, rc, rot, ih, rcols, cc, ir2, ccols);
    return Py_BuildValue("NN", value, gradient);
columns:
    PyErr_SetString(PyExc_ValueError, "an obstacle column is outside [0, obstacles)");
fail:
    release(points, rc, rot, ih, rcols, cc, ir2, ccols);
    release(value, gradient, NULL, NULL, NULL, NULL, NULL, NULL);
    return NULL;
}

static PyObject *thesis_gradient(PyObject *self, PyObject *args) {
    PyObject *ovals, *ograds, *ov, *ow, *op, *oparents;
    double gain;
    if (!PyArg_ParseTuple(args, "OOdOOOO", &ovals, &ograds, &gain, &ov, &ow, &op, &oparents))
        return NULL;
    PyArrayObject *v = NULL, *w = NULL, *values = NULL, *grads = NULL, *points = NULL,
                  *parents = NULL, *out = NULL;
    npy_intp n;
    if (!motion(ov, ow, &v, &w, &n)) goto fail;
    values = as_array(ovals, NPY_DOUBLE, 2, "values");
    grads = values ? as_array(ograds, NPY_DOUBLE, 3, "gradients") : NULL;
    points = grads ? as_array(op, NPY_DOUBLE, 2, "points") : NULL;
    parents = points ? as_array(oparents, NPY_INT64, 1, "parents") : NULL;
    if (!parents) goto fail;
    npy_intp count = PyArray_DIM(values, 0), O = PyArray_DIM(values, 1);
    if (!has_size(grads, 0, count, "gradients") || !has_size(grads, 1, O, "gradients") ||
        !has_size(grads, 2, 2, "gradients") || !has_size(points, 0, count, "points") ||
        !has_size(points, 1, 2, "points") || !has_size(parents, 0, count, "parents")) goto fail;
    npy_intp dims[1] = {n};
    out = new_array(1, dims, 1);
    if (!out) goto fail;
    const double *val = D(values), *g = D(grads), *vv = D(v), *ww = D(w), *p = D(points);
    const npy_int64 *par = I64(parents);
    double *o = D(out);
    for (npy_intp k = 0; k < count * O; k++) {
        if (!(val[k] > 1.0)) { /* a midpoint on or inside a contour: outside the domain */
            release(v, w, values, grads, points, parents, NULL, NULL);
            return Py_BuildValue("ON", Py_False, out);
        }
    }
    for (npy_intp i = 0; i < count; i++) {
        double fx = 0.0, fy = 0.0;
        for (npy_intp k = 0; k < O; k++) {
            double gap = val[i * O + k] - 1.0, weight = gain / (gap * gap);
            fx += weight * g[(i * O + k) * 2];
            fy += weight * g[(i * O + k) * 2 + 1];
        }
        double px = p[2 * i], py = p[2 * i + 1];
        npy_intp top = par[i] < n ? (npy_intp)par[i] : n;
        for (npy_intp j = 0; j < top; j++) {
            o[j] -= fx * (vv[j] - py * ww[j]) + fy * (vv[n + j] + px * ww[j]);
        }
    }
    release(v, w, values, grads, points, parents, NULL, NULL);
    return Py_BuildValue("ON", Py_True, out);
fail:
    release(v, w, values, grads, points, parents, out, NULL);
    return NULL;
}

/* ---- distances: gradients and checks --------------------------------------------------- */

static PyObject *distance_gradients(PyObject *self, PyObject *args) {
    PyObject *op, *on, *oj, *orows, *olinks, *omoves;
    if (!PyArg_ParseTuple(args, "OOOOOO", &op, &on, &oj, &orows, &olinks, &omoves)) return NULL;
    PyArrayObject *points = as_array(op, NPY_DOUBLE, 2, "points");
    PyArrayObject *normals = points ? as_array(on, NPY_DOUBLE, 2, "normals") : NULL;
    PyArrayObject *J = normals ? as_array(oj, NPY_DOUBLE, 2, "world_jacobian") : NULL;
    PyArrayObject *rows = J ? as_array(orows, NPY_INT64, 1, "rows") : NULL;
    PyArrayObject *links = rows ? as_array(olinks, NPY_INT64, 1, "links") : NULL;
    PyArrayObject *moves = links ? as_array(omoves, NPY_BOOL, 2, "moves") : NULL;
    PyArrayObject *out = NULL;
    if (!moves) goto fail;
    npy_intp pairs = PyArray_DIM(points, 0), count = PyArray_DIM(rows, 0);
    npy_intp n = PyArray_DIM(J, 1), L = PyArray_DIM(moves, 0);
    if (!has_size(points, 1, 3, "points") || !has_size(normals, 0, pairs, "normals") ||
        !has_size(normals, 1, 3, "normals") || !has_size(J, 0, 6, "world_jacobian") ||
        !has_size(links, 0, count, "links") || !has_size(moves, 1, n, "moves")) goto fail;
    for (npy_intp r = 0; r < count; r++) {
        if (I64(rows)[r] < 0 || I64(rows)[r] >= pairs || I64(links)[r] < 0 || I64(links)[r] >= L) {
            PyErr_SetString(PyExc_ValueError, "a row or link index is out of range");
            goto fail;
        }
    }
    npy_intp dims[2] = {count, n};
    out = new_array(2, dims, 1);
    if (!out) goto fail;
    const double *p = D(points), *nm = D(normals), *j6 = D(J);
    const npy_bool *mv = B(moves);
    double *o = D(out);
    for (npy_intp r = 0; r < count; r++) {
        npy_intp k = (npy_intp)I64(rows)[r], link = (npy_intp)I64(links)[r];
        double px = p[3 * k], py = p[3 * k + 1], pz = p[3 * k + 2];
        double nx = nm[3 * k], ny = nm[3 * k + 1], nz = nm[3 * k + 2];
        double mx = py * nz - pz * ny, my = pz * nx - px * nz, mz = px * ny - py * nx;
        for (npy_intp j = 0; j < n; j++) {
            if (mv[link * n + j]) {
                o[r * n + j] = -(nx * j6[j] + ny * j6[n + j] + nz * j6[2 * n + j] +
                                 mx * j6[3 * n + j] + my * j6[4 * n + j] + mz * j6[5 * n + j]);
            }
        }
    }
    release(points, normals, J, rows, links, moves, NULL, NULL);
    return (PyObject *)out;
fail:
    release(points, normals, J, rows, links, moves, out, NULL);
    return NULL;
}

static PyObject *pair_checks(PyObject *self, PyObject *args) {
    PyObject *od, *on, *opn;
    double implausible;
    if (!PyArg_ParseTuple(args, "OOOd", &od, &on, &opn, &implausible)) return NULL;
    PyArrayObject *distance = as_array(od, NPY_DOUBLE, 1, "distance");
    PyArrayObject *normals = distance ? as_array(on, NPY_DOUBLE, 2, "normals") : NULL;
    PyArrayObject *plane = normals ? as_array(opn, NPY_DOUBLE, 1, "plane_normal") : NULL;
    if (!plane || !has_size(normals, 1, 3, "normals") || !has_size(plane, 0, 3, "plane_normal")) {
        release(distance, normals, plane, NULL, NULL, NULL, NULL, NULL);
        return NULL;
    }
    const double *d = D(distance), *nm = D(normals), *pn = D(plane);
    int plausible = 1;
    for (npy_intp k = 0; k < PyArray_DIM(distance, 0); k++) {
        if (!(isfinite(d[k]) && fabs(d[k]) < implausible)) plausible = 0;
    }
    npy_intp worst = -1;
    double largest = 0.0;
    for (npy_intp k = 0; k < PyArray_DIM(normals, 0); k++) {
        double nx = nm[3 * k], ny = nm[3 * k + 1], nz = nm[3 * k + 2];
        if (!(fabs(sqrt(nx * nx + ny * ny + nz * nz) - 1.0) < 1e-6)) plausible = 0;
        double out = fabs(nx * pn[0] + ny * pn[1] + nz * pn[2]);
        if (worst < 0 || out > largest) {
            largest = out;
            worst = k;
        }
    }
    release(distance, normals, plane, NULL, NULL, NULL, NULL, NULL);
    return Py_BuildValue("Ond", plausible ? Py_True : Py_False, (Py_ssize_t)worst, largest);
}

/* ---- the broad phase: pairs within a distance (toolkit/collision/broad_phase.py) ------- */

/* max and min of finite doubles (fmax and fmin are library calls without fast-math). */
#define LARGER(x, y) ((x) > (y) ? (x) : (y))
#define SMALLER(x, y) ((x) < (y) ? (x) : (y))

/* The gap of the boxes [alo, ahi] and [blo, bhi] (2-D), as broad_phase.box_gaps computes it. */
static double box_gap(double alox, double aloy, double ahix, double ahiy, double blox,
                      double bloy, double bhix, double bhiy) {
    double gx = LARGER(LARGER(blox - ahix, alox - bhix), 0.0);
    double gy = LARGER(LARGER(bloy - ahiy, aloy - bhiy), 0.0);
    gx *= gx;
    gy *= gy;
    return sqrt(gx + gy);
}

/* The distance of (px, py) to the segment [a, b], as broad_phase.point_segment_distances. */
static double point_segment(double px, double py, double ax, double ay, double bx, double by) {
    double sx = bx - ax, sy = by - ay;
    double squared = sx * sx + sy * sy;
    double ox = px - ax, oy = py - ay;
    double along = ox * sx + oy * sy;
    double t = along / (squared > 0.0 ? squared : 1.0);
    if (t < 0.0) t = 0.0;
    if (t > 1.0) t = 1.0;
    double x = ox - t * sx, y = oy - t * sy;
    return sqrt(x * x + y * y);
}

/* A growable pair of int64 buffers (link, obstacle). */
typedef struct {
    npy_int64 *first, *second;
    npy_intp size, capacity;
} pair_buffer;

static int pair_push(pair_buffer *buffer, npy_int64 first, npy_int64 second) {
    if (buffer->size == buffer->capacity) {
        npy_intp capacity = buffer->capacity ? 2 * buffer->capacity : 256;
        npy_int64 *f = realloc(buffer->first, (size_t)capacity * sizeof(npy_int64));
        if (!f) return 0;
        buffer->first = f;
        npy_int64 *s = realloc(buffer->second, (size_t)capacity * sizeof(npy_int64));
        if (!s) return 0;
        buffer->second = s;
        buffer->capacity = capacity;
    }
    buffer->first[buffer->size] = first;
    buffer->second[buffer->size] = second;
    buffer->size++;
    return 1;
}

static PyArrayObject *int_array(const npy_int64 *values, npy_intp count) {
    npy_intp dims[1] = {count};
    PyArrayObject *out = (PyArrayObject *)PyArray_EMPTY(1, dims, NPY_INT64, 0);
    if (out && count) memcpy(PyArray_DATA(out), values, (size_t)count * sizeof(npy_int64));
    return out;
}

static PyObject *obstacle_pairs(PyObject *self, PyObject *args) {
    PyObject *oa, *ob, *orad, *oorig, *oshape, *ostarts, *oitems, *olo, *ohi, *oc, *obd;
    double cell, reach;
    if (!PyArg_ParseTuple(args, "OOOOdOOOOOOOd", &oa, &ob, &orad, &oorig, &cell, &oshape,
                          &ostarts, &oitems, &olo, &ohi, &oc, &obd, &reach))
        return NULL;
    PyArrayObject *a = as_array(oa, NPY_DOUBLE, 2, "a");
    PyArrayObject *b = a ? as_array(ob, NPY_DOUBLE, 2, "b") : NULL;
    PyArrayObject *radii = b ? as_array(orad, NPY_DOUBLE, 1, "radii") : NULL;
    PyArrayObject *origin = radii ? as_array(oorig, NPY_DOUBLE, 1, "origin") : NULL;
    PyArrayObject *shape = origin ? as_array(oshape, NPY_INT64, 1, "shape") : NULL;
    PyArrayObject *starts = shape ? as_array(ostarts, NPY_INT64, 1, "starts") : NULL;
    PyArrayObject *items = starts ? as_array(oitems, NPY_INT64, 1, "items") : NULL;
    PyArrayObject *lo = items ? as_array(olo, NPY_DOUBLE, 2, "lo") : NULL;
    PyArrayObject *hi = NULL, *centers = NULL, *bounds = NULL;
    pair_buffer found = {NULL, NULL, 0, 0};
    if (!lo) goto fail;
    hi = as_array(ohi, NPY_DOUBLE, 2, "hi");
    centers = hi ? as_array(oc, NPY_DOUBLE, 2, "centers") : NULL;
    bounds = centers ? as_array(obd, NPY_DOUBLE, 1, "bounds") : NULL;
    if (!bounds) goto fail;
    npy_intp L = PyArray_DIM(a, 0), O = PyArray_DIM(lo, 0), E = PyArray_DIM(items, 0);
    if (!has_size(a, 1, 2, "a") || !has_size(b, 0, L, "b") || !has_size(b, 1, 2, "b") ||
        !has_size(radii, 0, L, "radii") || !has_size(origin, 0, 2, "origin") ||
        !has_size(shape, 0, 2, "shape") || !has_size(lo, 1, 2, "lo") ||
        !has_size(hi, 0, O, "hi") || !has_size(hi, 1, 2, "hi") ||
        !has_size(centers, 0, O, "centers") || !has_size(centers, 1, 2, "centers") ||
        !has_size(bounds, 0, O, "bounds"))
        goto fail;
    const npy_int64 columns = I64(shape)[0], rows = I64(shape)[1], *st = I64(starts), *it = I64(items);
    if (columns < 1 || rows < 1 || PyArray_DIM(starts, 0) != columns * rows + 1) {
        PyErr_SetString(PyExc_ValueError, "starts must have one entry per cell and one more");
        goto fail;
    }
    const double *pa = D(a), *pb = D(b), *r = D(radii), *og = D(origin);
    const double *plo = D(lo), *phi = D(hi), *pc = D(centers), *pbd = D(bounds);
    for (npy_intp l = 0; l < L; l++) {
        double ax = pa[2 * l], ay = pa[2 * l + 1], bx = pb[2 * l], by = pb[2 * l + 1];
        double fx = floor((0.5 * (ax + bx) - og[0]) / cell);
        double fy = floor((0.5 * (ay + by) - og[1]) / cell);
        if (!(fx >= 0.0 && fx < (double)columns && fy >= 0.0 && fy < (double)rows)) continue;
        npy_intp c = (npy_intp)fx * (npy_intp)rows + (npy_intp)fy;
        if (st[c] < 0 || st[c] > st[c + 1] || st[c + 1] > E) { /* checked where read */
            PyErr_SetString(PyExc_ValueError, "starts must ascend within [0, len(items)]");
            goto fail;
        }
        double rl = r[l];
        double lox = SMALLER(ax, bx) - rl, loy = SMALLER(ay, by) - rl;
        double hix = LARGER(ax, bx) + rl, hiy = LARGER(ay, by) + rl;
        for (npy_int64 e = st[c]; e < st[c + 1]; e++) {
            npy_int64 o = it[e];
            if (o < 0 || o >= O) {
                PyErr_SetString(PyExc_ValueError, "an item is not an obstacle index");
                goto fail;
            }
            if (!(box_gap(lox, loy, hix, hiy, plo[2 * o], plo[2 * o + 1], phi[2 * o],
                          phi[2 * o + 1]) <= reach))
                continue;
            double bound = point_segment(pc[2 * o], pc[2 * o + 1], ax, ay, bx, by);
            bound -= pbd[o] + rl;
            if (!(bound <= reach)) continue;
            if (!pair_push(&found, (npy_int64)l, o)) {
                PyErr_NoMemory();
                goto fail;
            }
        }
    }
    PyArrayObject *links = int_array(found.first, found.size);
    PyArrayObject *obstacles = links ? int_array(found.second, found.size) : NULL;
    free(found.first);
    free(found.second);
    release(a, b, radii, origin, shape, starts, items, lo);
    release(hi, centers, bounds, NULL, NULL, NULL, NULL, NULL);
    if (!obstacles) {
        Py_XDECREF(links);
        return NULL;
    }
    return Py_BuildValue("NN", links, obstacles);
fail:
    free(found.first);
    free(found.second);
    release(a, b, radii, origin, shape, starts, items, lo);
    release(hi, centers, bounds, NULL, NULL, NULL, NULL, NULL);
    return NULL;
}

static PyObject *self_pairs(PyObject *self, PyObject *args) {
    PyObject *oa, *ob, *orad, *obd, *opairs;
    double reach;
    if (!PyArg_ParseTuple(args, "OOOOOd", &oa, &ob, &orad, &obd, &opairs, &reach)) return NULL;
    PyArrayObject *a = as_array(oa, NPY_DOUBLE, 2, "a");
    PyArrayObject *b = a ? as_array(ob, NPY_DOUBLE, 2, "b") : NULL;
    PyArrayObject *radii = b ? as_array(orad, NPY_DOUBLE, 1, "radii") : NULL;
    PyArrayObject *bounds = radii ? as_array(obd, NPY_DOUBLE, 1, "bounds") : NULL;
    PyArrayObject *pairs = bounds ? as_array(opairs, NPY_INT64, 2, "pairs") : NULL;
    npy_int64 *kept = NULL;
    double *box = NULL;
    if (!pairs) goto fail;
    npy_intp L = PyArray_DIM(a, 0), P = PyArray_DIM(pairs, 0);
    if (!has_size(a, 1, 2, "a") || !has_size(b, 0, L, "b") || !has_size(b, 1, 2, "b") ||
        !has_size(radii, 0, L, "radii") || !has_size(bounds, 0, L, "bounds") ||
        (P && !has_size(pairs, 1, 2, "pairs")))
        goto fail;
    const npy_int64 *pp = I64(pairs);
    for (npy_intp k = 0; k < 2 * P; k++) {
        if (pp[k] < 0 || pp[k] >= L) {
            PyErr_SetString(PyExc_ValueError, "a pair names a link out of range");
            goto fail;
        }
    }
    kept = malloc((size_t)(P ? P : 1) * sizeof(npy_int64));
    if (!kept) {
        PyErr_NoMemory();
        goto fail;
    }
    const double *pa = D(a), *pb = D(b), *r = D(radii), *bd = D(bounds);
    box = malloc((size_t)(L ? L : 1) * 6 * sizeof(double)); /* lo, hi, centre per link */
    if (!box) {
        PyErr_NoMemory();
        goto fail;
    }
    for (npy_intp l = 0; l < L; l++) {
        double ax = pa[2 * l], ay = pa[2 * l + 1], bx = pb[2 * l], by = pb[2 * l + 1];
        box[6 * l] = SMALLER(ax, bx) - r[l];
        box[6 * l + 1] = SMALLER(ay, by) - r[l];
        box[6 * l + 2] = LARGER(ax, bx) + r[l];
        box[6 * l + 3] = LARGER(ay, by) + r[l];
        box[6 * l + 4] = 0.5 * (ax + bx);
        box[6 * l + 5] = 0.5 * (ay + by);
    }
    npy_intp count = 0;
    for (npy_intp k = 0; k < P; k++) {
        const double *u = box + 6 * pp[2 * k], *v = box + 6 * pp[2 * k + 1];
        if (!(box_gap(u[0], u[1], u[2], u[3], v[0], v[1], v[2], v[3]) <= reach)) continue;
        double ox = v[4] - u[4], oy = v[5] - u[5];
        double circle = sqrt(ox * ox + oy * oy);
        circle -= bd[pp[2 * k]] + bd[pp[2 * k + 1]];
        if (!(circle <= reach)) continue;
        kept[count++] = (npy_int64)k;
    }
    PyArrayObject *out = int_array(kept, count);
    free(kept);
    free(box);
    release(a, b, radii, bounds, pairs, NULL, NULL, NULL);
    return (PyObject *)out;
fail:
    free(kept);
    free(box);
    release(a, b, radii, bounds, pairs, NULL, NULL, NULL);
    return NULL;
}

/* ---- the two-level exact priority solve (4.17), (4.18) -------------------------------- */

static PyObject *two_level_exact(PyObject *self, PyObject *args) {
    PyObject *oj, *ob1, *ob2;
    double rcond, epsilon, max_damping, condition;
    if (!PyArg_ParseTuple(args, "OOOdddd", &oj, &ob1, &ob2, &rcond, &epsilon, &max_damping,
                          &condition)) return NULL;
    PyArrayObject *Ja = as_array(oj, NPY_DOUBLE, 2, "J");
    PyArrayObject *b1a = Ja ? as_array(ob1, NPY_DOUBLE, 1, "b1") : NULL;
    PyArrayObject *b2a = b1a ? as_array(ob2, NPY_DOUBLE, 1, "b2") : NULL;
    PyArrayObject *xa = NULL, *inva = NULL, *pa = NULL;
    if (!b2a || !has_size(Ja, 0, 2, "J") || !has_size(b1a, 0, 2, "b1")) goto fail;
    npy_intp n = PyArray_DIM(Ja, 1);
    if (!has_size(b2a, 0, n, "b2")) goto fail;
    npy_intp xd[1] = {n}, id[2] = {n, 2}, pd[2] = {n, n};
    xa = new_array(1, xd, 1);
    inva = new_array(2, id, 1);
    pa = new_array(2, pd, 1);
    if (!xa || !inva || !pa) goto fail;
    const double *J = D(Ja), *b1 = D(b1a), *b2 = D(b2a);
    double *x = D(xa), *inverse = D(inva), *projector = D(pa);
    double s1 = 0.0, s2 = 0.0, trace = 0.0;
    long rank = 0;
    double *x1 = PyMem_Malloc((size_t)(n > 0 ? n : 1) * sizeof(double));
    if (x1 == NULL) {
        PyErr_NoMemory();
        goto fail;
    }
    int status = two_level_closed_form(J, b1, b2, n, rcond, epsilon, max_damping, condition, x,
                                       inverse, projector, x1, &s1, &s2, &trace);
    PyMem_Free(x1);
    if (status == SOLVED) rank = lround(trace);
    release(Ja, b1a, b2a, NULL, NULL, NULL, NULL, NULL);
    return Py_BuildValue("iNNddNl", status, xa, inva, s1, s2, pa, rank);
fail:
    release(Ja, b1a, b2a, xa, inva, pa, NULL, NULL);
    return NULL;
}

/* ---- the clearance constraint's curvature terms ----------------------------------------- */

/* kappa of every pair: d'' - (dd/dq) q'' at q'' = 0 (toolkit/tasks/clearance_constraint.py,
 * ClearanceConstraint.curvatures, from its witness points, link motion and features). */
static PyObject *clearance_curvatures(PyObject *self, PyObject *args) {
    PyObject *objects[10];
    double at_end;
    if (!PyArg_ParseTuple(args, "OOOOOOOOOOd", &objects[0], &objects[1], &objects[2],
                          &objects[3], &objects[4], &objects[5], &objects[6], &objects[7],
                          &objects[8], &objects[9], &at_end)) return NULL;
    static const char *names[10] = {"n", "b", "start", "end", "origin", "velocity",
                                    "acceleration", "omega", "points", "is_point"};
    PyArrayObject *a[10] = {NULL};
    PyArrayObject *out = NULL;
    npy_intp count = -1;
    for (int k = 0; k < 10; k++) {
        int one_d = (k == 7 || k == 9);
        a[k] = as_array(objects[k], k == 9 ? NPY_BOOL : NPY_DOUBLE, one_d ? 1 : 2, names[k]);
        if (!a[k]) goto fail;
        if (count < 0) count = PyArray_DIM(a[k], 0);
        if (!has_size(a[k], 0, count, names[k]) || (!one_d && !has_size(a[k], 1, 2, names[k])))
            goto fail;
    }
    npy_intp dims[1] = {count};
    out = new_array(1, dims, 0);
    if (!out) goto fail;
    const double *n = D(a[0]), *b = D(a[1]), *st = D(a[2]), *en = D(a[3]), *org = D(a[4]);
    const double *vel = D(a[5]), *acc = D(a[6]), *om = D(a[7]), *pts = D(a[8]);
    const npy_bool *is_point = B(a[9]);
    double *o = D(out);
    for (npy_intp p = 0; p < count; p++) {
        double nx = n[2 * p], ny = n[2 * p + 1], bx = b[2 * p], by = b[2 * p + 1];
        double w = om[p];
        double ox = bx - org[2 * p], oy = by - org[2 * p + 1];
        double vbx = vel[2 * p] - w * oy, vby = vel[2 * p + 1] + w * ox; /* + w R90 offset */
        double abx = acc[2 * p] - w * w * ox, aby = acc[2 * p + 1] - w * w * oy;
        double kappa = -(nx * abx + ny * aby);
        if (is_point[p]) {
            double rho = (pts[2 * p] - bx) * nx + (pts[2 * p + 1] - by) * ny;
            double ax = en[2 * p] - st[2 * p], ay = en[2 * p + 1] - st[2 * p + 1];
            double length2 = ax * ax + ay * ay;
            double along = ((bx - st[2 * p]) * ax + (by - st[2 * p + 1]) * ay) /
                           (length2 > 0.0 ? length2 : 1.0);
            int cap = length2 == 0.0 || along <= at_end || along >= 1.0 - at_end;
            if (cap) {
                double v_n = nx * vbx + ny * vby;
                kappa += (vbx * vbx + vby * vby - v_n * v_n) / rho;
            } else {
                double length = sqrt(length2), scale = length > 0.0 ? length : 1.0;
                double ux = ax / scale, uy = ay / scale;
                double sigma = nx * (-uy) + ny * ux; /* n . (R90 u) */
                kappa += 2.0 * sigma * w * (ux * vbx + uy * vby) - w * w * rho;
            }
        }
        o[p] = kappa;
    }
    for (int k = 0; k < 10; k++) Py_XDECREF(a[k]);
    return (PyObject *)out;
fail:
    for (int k = 0; k < 10; k++) Py_XDECREF(a[k]);
    Py_XDECREF(out);
    return NULL;
}

/* ---- the tip task's acceleration target (5.6) ------------------------------------------ */

static PyObject *tracking_acceleration(PyObject *self, PyObject *args) {
    PyObject *or, *ord, *ordd, *otip, *oj, *oqd, *ojdq;
    double c1, c2;
    if (!PyArg_ParseTuple(args, "OOOOOOOdd", &or, &ord, &ordd, &otip, &oj, &oqd, &ojdq, &c1, &c2))
        return NULL;
    PyArrayObject *r = as_array(or, NPY_DOUBLE, 1, "r");
    PyArrayObject *rd = r ? as_array(ord, NPY_DOUBLE, 1, "rd") : NULL;
    PyArrayObject *rdd = rd ? as_array(ordd, NPY_DOUBLE, 1, "rdd") : NULL;
    PyArrayObject *tip = rdd ? as_array(otip, NPY_DOUBLE, 1, "tip") : NULL;
    PyArrayObject *J = tip ? as_array(oj, NPY_DOUBLE, 2, "J") : NULL;
    PyArrayObject *qd = J ? as_array(oqd, NPY_DOUBLE, 1, "qd") : NULL;
    PyArrayObject *jdq = qd ? as_array(ojdq, NPY_DOUBLE, 1, "jdot_qdot") : NULL;
    PyArrayObject *out = NULL;
    if (!jdq) goto fail;
    npy_intp m = PyArray_DIM(r, 0), n = PyArray_DIM(qd, 0);
    if (!has_size(rd, 0, m, "rd") || !has_size(rdd, 0, m, "rdd") || !has_size(tip, 0, m, "tip") ||
        !has_size(J, 0, m, "J") || !has_size(J, 1, n, "J") || !has_size(jdq, 0, m, "jdot_qdot"))
        goto fail;
    npy_intp dims[1] = {m};
    out = new_array(1, dims, 0);
    if (!out) goto fail;
    const double *pr = D(r), *prd = D(rd), *prdd = D(rdd), *pt = D(tip), *pj = D(J);
    const double *pqd = D(qd), *pjdq = D(jdq);
    double *o = D(out);
    for (npy_intp a = 0; a < m; a++) {
        double velocity = 0.0;
        for (npy_intp j = 0; j < n; j++) velocity += pj[a * n + j] * pqd[j];
        o[a] = prdd[a] - pjdq[a] + c1 * (prd[a] - velocity) + c2 * (pr[a] - pt[a]);
    }
    release(r, rd, rdd, tip, J, qd, jdq, NULL);
    return (PyObject *)out;
fail:
    release(r, rd, rdd, tip, J, qd, jdq, out);
    return NULL;
}

/* ---- Yoshikawa's manipulability (5.16) and the joint-limit barrier (5.13) -------------- */

/* (found, w, dw/dq): w always (planar_manipulability); dw/dq from W = adj(J J^T) J / w where
 * w > GRAM_THRESHOLD (a + c), found False (the caller takes the SVD for it) below. */
static PyObject *revolute_manipulability(PyObject *self, PyObject *args) {
    PyObject *oj, *ov, *ow, *ot;
    if (!PyArg_ParseTuple(args, "OOOO", &oj, &ov, &ow, &ot)) return NULL;
    PyArrayObject *v = NULL, *w = NULL, *Ja = NULL, *tip = NULL, *out = NULL, *own = NULL;
    npy_intp n;
    if (!motion(ov, ow, &v, &w, &n)) goto fail;
    Ja = as_array(oj, NPY_DOUBLE, 2, "J");
    tip = Ja ? as_array(ot, NPY_DOUBLE, 1, "tip") : NULL;
    if (!tip || !has_size(Ja, 0, 2, "J") || !has_size(Ja, 1, n, "J") ||
        !has_size(tip, 0, 2, "tip")) goto fail;
    npy_intp dims[1] = {n};
    out = new_array(1, dims, 1);
    own = new_array(1, dims, 1);
    if (!out || !own) goto fail;
    const double *J = D(Ja), *vv = D(v), *ww = D(w), *tp = D(tip);
    double *g = D(out), *mine = D(own);
    double value = planar_manipulability(J, n), a, b, c;
    tip_gram(J, n, &a, &b, &c);
    int found = revolute_manipulability_gradient(J, vv, ww, tp, n, a, b, c, value, g, mine);
    release(v, w, Ja, tip, own, NULL, NULL, NULL);
    return Py_BuildValue("OdN", found ? Py_True : Py_False, value, out);
fail:
    release(v, w, Ja, tip, out, own, NULL, NULL);
    return NULL;
}

static PyObject *joint_limit_gradient(PyObject *self, PyObject *args) {
    PyObject *oq, *om;
    double gain;
    if (!PyArg_ParseTuple(args, "OOd", &oq, &om, &gain)) return NULL;
    PyArrayObject *q = as_array(oq, NPY_DOUBLE, 1, "q");
    PyArrayObject *qmax = q ? as_array(om, NPY_DOUBLE, 1, "q_max") : NULL;
    PyArrayObject *out = NULL;
    if (!qmax || !has_size(qmax, 0, PyArray_DIM(q, 0), "q_max")) goto fail;
    npy_intp n = PyArray_DIM(q, 0), dims[1] = {n};
    out = new_array(1, dims, 1);
    if (!out) goto fail;
    int inside = joint_limit_gradient_into(D(q), D(qmax), n, gain, D(out));
    release(q, qmax, NULL, NULL, NULL, NULL, NULL, NULL);
    return Py_BuildValue("ON", inside ? Py_True : Py_False, out);
fail:
    release(q, qmax, out, NULL, NULL, NULL, NULL, NULL);
    return NULL;
}

/* ---- the module ----------------------------------------------------------------------- */

static PyMethodDef methods[] = {
    {"checked_copy", checked_copy, METH_VARARGS, "A read-only checked copy of a state vector."},
    {"planar_state", planar_state, METH_VARARGS, "(v, w, tip, J_tip, midpoints) at once."},
    {"points_jacobians", points_jacobians, METH_VARARGS, "(P, 2, n) plane point Jacobians."},
    {"thesis_contours", thesis_contours, METH_VARARGS, "C_o and its gradient (5.15)."},
    {"thesis_gradient", thesis_gradient, METH_VARARGS, "dP_o/dtheta (5.12)."},
    {"distance_gradients", distance_gradients, METH_VARARGS, "dd/dq of coal pairs."},
    {"pair_checks", pair_checks, METH_VARARGS, "Plausibility of coal's answers."},
    {"obstacle_pairs", obstacle_pairs, METH_VARARGS, "Link-obstacle pairs within reach."},
    {"self_pairs", self_pairs, METH_VARARGS, "Self pairs within reach."},
    {"two_level_exact", two_level_exact, METH_VARARGS, "The two-level exact solve."},
    {"clearance_curvatures", clearance_curvatures, METH_VARARGS, "kappa of each watched pair."},
    {"tracking_acceleration", tracking_acceleration, METH_VARARGS, "h1 of (5.6)."},
    {"revolute_manipulability", revolute_manipulability, METH_VARARGS, "w and dw/dq."},
    {"joint_limit_gradient", joint_limit_gradient, METH_VARARGS, "dP_J/dtheta (5.13)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_step_kernels",
    "The compiled kernels of the control step (see toolkit.compiled.step_kernels).", -1, methods,
};

PyMODINIT_FUNC PyInit__step_kernels(void) {
    import_array();
    PyObject *m = PyModule_Create(&module);
    if (m == NULL) return NULL;
    if (PyModule_AddIntConstant(m, "ABI", ABI) < 0 ||
        PyModule_AddIntConstant(m, "SOLVED", SOLVED) < 0 ||
        PyModule_AddIntConstant(m, "NOT_CLOSED_FORM", NOT_CLOSED_FORM) < 0 ||
        PyModule_AddIntConstant(m, "NOT_FINITE", NOT_FINITE) < 0 ||
        PyModule_AddIntConstant(m, "DAMPED", DAMPED) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
