#include <cctype>
#include <cmath>
#include <cstdlib>

#include "core/error.h"
#include "render/field.h"

namespace iris {

namespace {

std::string trim(const std::string& s) {
    size_t b = s.find_first_not_of(" \t\n");
    if (b == std::string::npos) return "";
    size_t e = s.find_last_not_of(" \t\n");
    return s.substr(b, e - b + 1);
}

}  // namespace

Expression parse_expression(const std::string& text, const std::string& key) {
    Expression expression;
    std::string rest = text;
    bool first = true;
    while (!trim(rest).empty() || first) {
        size_t bar = rest.find('|');
        std::string term = trim(rest.substr(0, bar));
        rest = bar == std::string::npos ? "" : rest.substr(bar + 1);
        if (term.empty()) {
            if (first && bar == std::string::npos) break;  // the empty expression
            throw Error(key + ": empty term in expression '" + text + "'");
        }
        std::string name = term, argument;
        size_t open = term.find('(');
        if (open != std::string::npos) {
            if (term.back() != ')') throw Error(key + ": missing ')' in '" + term + "'");
            name = trim(term.substr(0, open));
            argument = trim(term.substr(open + 1, term.size() - open - 2));
        }
        auto vector_op = [&](VectorOp op) {
            if (!first) throw Error(key + ": '" + name + "' must come first in the expression");
            if (!argument.empty()) throw Error(key + ": '" + name + "' takes no argument");
            expression.vector_op = op;
        };
        auto scalar_op = [&](ScalarOp op, bool takes_argument) {
            if (expression.count == kMaxExpressionOps)
                throw Error(key + ": more than " + std::to_string(kMaxExpressionOps) + " operations");
            float value = 0;
            if (takes_argument) {
                char* end = nullptr;
                value = std::strtof(argument.c_str(), &end);
                if (argument.empty() || *end != '\0' || !std::isfinite(value))
                    throw Error(key + ": '" + name + "' needs a finite number argument, got '" + argument + "'");
            } else if (!argument.empty()) {
                throw Error(key + ": '" + name + "' takes no argument");
            }
            expression.ops[expression.count] = op;
            expression.arguments[expression.count] = value;
            ++expression.count;
        };
        if (name == "length" || name == "magnitude") vector_op(VectorOp::length);
        else if (name == "length2" || name == "squared") vector_op(VectorOp::length_squared);
        else if (name == "x") vector_op(VectorOp::component_x);
        else if (name == "y") vector_op(VectorOp::component_y);
        else if (name == "z") vector_op(VectorOp::component_z);
        else if (name == "mul") scalar_op(ScalarOp::mul, true);
        else if (name == "add") scalar_op(ScalarOp::add, true);
        else if (name == "pow") scalar_op(ScalarOp::pow, true);
        else if (name == "abs") scalar_op(ScalarOp::abs, false);
        else if (name == "sqrt") scalar_op(ScalarOp::sqrt, false);
        else if (name == "square") scalar_op(ScalarOp::square, false);
        else if (name == "log10") scalar_op(ScalarOp::log10, false);
        else if (name == "negate") scalar_op(ScalarOp::negate, false);
        else
            throw Error(key + ": unknown operation '" + name +
                        "' (expected length, length2, x, y, z, mul, add, pow, abs, sqrt, square, log10, negate)");
        first = false;
    }
    return expression;
}

void validate_expression(const Expression& expression, int components, const std::string& key) {
    if (components == 1 && expression.vector_op != VectorOp::first)
        throw Error(key + ": a vector operation (length, x, y, z) on a scalar field");
}

}  // namespace iris
