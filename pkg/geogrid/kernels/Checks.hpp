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

} // namespace geogrid
