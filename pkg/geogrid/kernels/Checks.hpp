// Error messages for bad parameters: name the object, the attribute, the value and what
// was expected, so that a user can fix the input before any simulation time is spent.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace geogrid {

[[noreturn]] inline void rejectValue(const std::string& who, const std::string& name, double value, const std::string& expected)
{
	std::ostringstream msg;
	msg.precision(10);
	msg << who << "." << name << " = " << value << " is invalid: expected " << expected;
	throw std::invalid_argument(msg.str());
}

// A parallelMode switched on in a YADE built without MPI (YADE_MPI undefined): `who` is the
// class whose attribute it is.
[[noreturn]] inline void rejectParallelModeWithoutMpi(const std::string& who)
{
	throw std::runtime_error(who + ".parallelMode is True, but this YADE is built without MPI: expected False, or a YADE built "
	                               "with its MPI feature (scripts/bootstrap --mpi)");
}

} // namespace geogrid
