/* native_path.c - the native hot path of the status shim (see native_path.h).
 *
 * The slave (fmu_src/native_path.py) registers, once per instance, its compiled step (a
 * numba cfunc), a callback for the step's warnings, its input array (where its own
 * setters keep the inputs too) and output array, and the value references of both; it
 * arms the path with the step's arguments (pointers to the model's arrays) after
 * initialisation, after a step it took itself and after a state restore, again whenever
 * the arrays were reallocated. While armed:
 *  - fmi2SetReal of registered inputs writes the input array;
 *  - fmi2DoStep runs the compiled step; when it declines (code 0: an input to reject, a
 *    step that changes the model's arrays (TetherCage's split or merge of the top
 *    element), anything it does not cover) the call goes to Python,
 *    which takes the step as always (and re-arms);
 *  - after a native step fmi2GetReal/GetInteger/GetBoolean of registered outputs (or
 *    inputs) read the arrays.
 * Any other call that pythonfmu serves, and may change the model, disarms first
 * (native_disarm). One instance's state only: no globals.
 */
#include "native_path.h"

#include <string.h>

static void copy_vrs(fmi2ValueReference *to, const fmi2ValueReference *from, size_t n)
{
    memcpy(to, from, n * sizeof *to);
}

int native_setup(NativePath *p, native_step_fn step, native_warn_fn warn, double *inputs, size_t n_inputs,
                 const fmi2ValueReference input_vr[], double *outputs, size_t n_real,
                 const fmi2ValueReference real_vr[], size_t n_integer, const fmi2ValueReference integer_vr[],
                 size_t n_boolean, const fmi2ValueReference boolean_vr[])
{
    if (!step || !inputs || !outputs || n_inputs > NATIVE_MAX_VARIABLES || n_real > NATIVE_MAX_VARIABLES
        || n_integer > NATIVE_MAX_VARIABLES || n_boolean > NATIVE_MAX_VARIABLES)
        return 0;
    native_disarm(p);
    p->step = step;
    p->warn = warn;
    p->inputs = inputs;
    p->outputs = outputs;
    p->n_inputs = n_inputs;
    p->n_real = n_real;
    p->n_integer = n_integer;
    p->n_boolean = n_boolean;
    copy_vrs(p->input_vr, input_vr, n_inputs);
    copy_vrs(p->real_vr, real_vr, n_real);
    copy_vrs(p->integer_vr, integer_vr, n_integer);
    copy_vrs(p->boolean_vr, boolean_vr, n_boolean);
    return 1;
}

void native_arm(NativePath *p, double **arrays, int64_t *ints)
{
    p->arrays = arrays;
    p->ints = ints;
    p->armed = p->step && arrays && ints;
    p->fresh = 0;
}

void native_disarm(NativePath *p)
{
    p->armed = p->fresh = 0;
    p->arrays = NULL;
    p->ints = NULL;
}

/* Position of vr in list[0..n), or -1. */
static long find(const fmi2ValueReference *list, size_t n, fmi2ValueReference vr)
{
    for (size_t i = 0; i < n; i++)
        if (list[i] == vr)
            return (long)i;
    return -1;
}

int native_set_real(NativePath *p, const fmi2ValueReference vr[], size_t nvr, const fmi2Real value[])
{
    if (!p->armed || (nvr && (!vr || !value)))
        return 0;
    for (size_t i = 0; i < nvr; i++)
        if (find(p->input_vr, p->n_inputs, vr[i]) < 0)
            return 0;
    for (size_t i = 0; i < nvr; i++)
        p->inputs[find(p->input_vr, p->n_inputs, vr[i])] = value[i];
    return 1;
}

/* Where the value of Real vr is, or NULL (outputs only after a native step). */
static const double *real_source(const NativePath *p, fmi2ValueReference vr)
{
    long i = find(p->real_vr, p->n_real, vr);
    if (i >= 0)
        return p->fresh ? p->outputs + i : NULL;
    i = find(p->input_vr, p->n_inputs, vr);
    return i >= 0 ? p->inputs + i : NULL;
}

int native_get_real(const NativePath *p, const fmi2ValueReference vr[], size_t nvr, fmi2Real value[])
{
    if (!p->armed || (nvr && (!vr || !value)))
        return 0;
    for (size_t i = 0; i < nvr; i++)
        if (!real_source(p, vr[i]))
            return 0;
    for (size_t i = 0; i < nvr; i++)
        value[i] = *real_source(p, vr[i]);
    return 1;
}

int native_get_integer(const NativePath *p, const fmi2ValueReference vr[], size_t nvr, fmi2Integer value[])
{
    if (!p->fresh || (nvr && (!vr || !value)))
        return 0;
    for (size_t i = 0; i < nvr; i++)
        if (find(p->integer_vr, p->n_integer, vr[i]) < 0)
            return 0;
    for (size_t i = 0; i < nvr; i++)
        value[i] = (fmi2Integer)p->outputs[p->n_real + (size_t)find(p->integer_vr, p->n_integer, vr[i])];
    return 1;
}

int native_get_boolean(const NativePath *p, const fmi2ValueReference vr[], size_t nvr, fmi2Boolean value[])
{
    if (!p->fresh || (nvr && (!vr || !value)))
        return 0;
    size_t first = p->n_real + p->n_integer;
    for (size_t i = 0; i < nvr; i++)
        if (find(p->boolean_vr, p->n_boolean, vr[i]) < 0)
            return 0;
    for (size_t i = 0; i < nvr; i++)
        value[i] = p->outputs[first + (size_t)find(p->boolean_vr, p->n_boolean, vr[i])] != 0.0 ? fmi2True : fmi2False;
    return 1;
}

int native_do_step(NativePath *p, fmi2Real t, fmi2Real h)
{
    int32_t code = p->armed ? p->step(p->arrays, p->ints, t, h) : 0;
    if (!(code & 1)) {
        native_disarm(p);               /* Python takes the step (and arms again) */
        p->python_steps++;
        return 0;
    }
    p->native_steps++;
    p->fresh = 1;
    if ((code >> 1) && p->warn)
        p->warn(code, t, h);
    return 1;
}
