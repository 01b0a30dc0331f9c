// A C interface to Ruckig's offline calculation and trajectory sampling, for numba-compiled
// code (anthro_stack/control/ruckig_c.py builds this file with the vendored Ruckig sources).
// The calculator is the one Ruckig's Python binding exposes (Ruckig<DynamicDOFs, StandardVector,
// throw_error = true>), so a plan here is the binding's plan bit for bit (checked on load).
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <ruckig/ruckig.hpp>

namespace {

using Calculator = ruckig::Ruckig<ruckig::DynamicDOFs, ruckig::StandardVector, true>;
using Plan = ruckig::Trajectory<ruckig::DynamicDOFs>;

struct Planner {
    Calculator calculator;
    ruckig::InputParameter<ruckig::DynamicDOFs> input;
    std::vector<double> p, v, a, j;  // at_time's outputs

    explicit Planner(size_t dofs): calculator(dofs), input(dofs), p(dofs), v(dofs), a(dofs), j(dofs) {}
};

thread_local std::string last_error;

}  // namespace

extern "C" {

// Result codes besides Ruckig's own (ruckig::Result: 0 Working, negative errors)
const int AK_RUCKIG_ERROR = -1000;  // the calculation threw a ruckig::RuckigError
const int AK_OTHER_ERROR = -1001;   // any other exception (e.g. bad_alloc)

void* ak_planner_new(size_t dofs, const double* max_velocity, const double* max_acceleration,
                     const double* max_jerk) {
    try {
        auto* planner = new Planner(dofs);
        for (size_t i = 0; i < dofs; ++i) {
            planner->input.max_velocity[i] = max_velocity[i];
            planner->input.max_acceleration[i] = max_acceleration[i];
            planner->input.max_jerk[i] = max_jerk[i];
        }
        return planner;
    } catch (...) {
        return nullptr;
    }
}

void ak_planner_free(void* planner) { delete static_cast<Planner*>(planner); }

void* ak_plan_new(size_t dofs) {
    try {
        return new Plan(dofs);
    } catch (...) {
        return nullptr;
    }
}

void ak_plan_free(void* plan) { delete static_cast<Plan*>(plan); }

// Plan from the current state (position, velocity, acceleration) to rest at target (interface
// 0: position) or to zero velocity (interface 1: velocity; target unused).
int ak_calculate(void* planner, void* plan, int interface, const double* position,
                 const double* velocity, const double* acceleration, const double* target) {
    auto& pl = *static_cast<Planner*>(planner);
    auto& input = pl.input;
    input.control_interface = interface == 0 ? ruckig::ControlInterface::Position : ruckig::ControlInterface::Velocity;
    for (size_t i = 0; i < input.degrees_of_freedom; ++i) {
        input.current_position[i] = position[i];
        input.current_velocity[i] = velocity[i];
        input.current_acceleration[i] = acceleration[i];
        input.target_position[i] = target[i];
    }
    try {
        return static_cast<int>(pl.calculator.calculate(input, *static_cast<Plan*>(plan)));
    } catch (const ruckig::RuckigError& error) {
        last_error = error.what();
        return AK_RUCKIG_ERROR;
    } catch (const std::exception& error) {
        last_error = error.what();
        return AK_OTHER_ERROR;
    }
}

double ak_duration(const void* plan) { return static_cast<const Plan*>(plan)->get_duration(); }

// The plan's state at time [s] into position (and velocity, acceleration unless null).
void ak_at_time(void* planner, const void* plan, double time, double* position, double* velocity,
                double* acceleration) {
    auto& pl = *static_cast<Planner*>(planner);
    size_t section;
    static_cast<const Plan*>(plan)->at_time(time, pl.p, pl.v, pl.a, pl.j, section);
    const size_t bytes = pl.p.size() * sizeof(double);
    std::memcpy(position, pl.p.data(), bytes);
    if (velocity != nullptr) std::memcpy(velocity, pl.v.data(), bytes);
    if (acceleration != nullptr) std::memcpy(acceleration, pl.a.data(), bytes);
}

// The last error's message (of this thread) into buffer (NUL-terminated); returns its length.
size_t ak_last_error(char* buffer, size_t size) {
    if (size == 0) return last_error.size();
    const size_t k = last_error.size() < size ? last_error.size() : size - 1;
    std::memcpy(buffer, last_error.data(), k);
    buffer[k] = '\0';
    return last_error.size();
}

}  // extern "C"
