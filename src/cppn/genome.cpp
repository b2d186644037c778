#include "genome.hpp"

#include <algorithm>
#include <unordered_map>
#include <utility>
#include <vector>

namespace cppn {

namespace {

struct Names {
    PyObject *nodes, *connections, *enabled, *weight, *activation, *aggregation, *bias, *response, *sum;
};

const Names& names() {
    static const Names n{PyUnicode_InternFromString("nodes"),      PyUnicode_InternFromString("connections"),
                         PyUnicode_InternFromString("enabled"),    PyUnicode_InternFromString("weight"),
                         PyUnicode_InternFromString("activation"), PyUnicode_InternFromString("aggregation"),
                         PyUnicode_InternFromString("bias"),       PyUnicode_InternFromString("response"),
                         PyUnicode_InternFromString("sum")};
    return n;
}

// Owned reference, released at scope exit.
struct Ref {
    PyObject* p;
    explicit Ref(PyObject* o) : p(o) {}
    ~Ref() { Py_XDECREF(p); }
    Ref(const Ref&) = delete;
    Ref& operator=(const Ref&) = delete;
};

struct Link {
    long long src;
    double weight;
};

struct Reject {};  // anything the Python compiler has to judge

long long as_key(PyObject* o) {
    if (!PyLong_Check(o)) throw Reject{};
    const long long v = PyLong_AsLongLong(o);
    if (v == -1 && PyErr_Occurred()) throw Reject{};
    return v;
}

double as_double(PyObject* o) {
    const double v = PyFloat_AsDouble(o);
    if (v == -1.0 && PyErr_Occurred()) throw Reject{};
    return v;
}

PyObject* attr(PyObject* o, PyObject* name) {  // new reference
    PyObject* v = PyObject_GetAttr(o, name);
    if (!v) throw Reject{};
    return v;
}

Program read(PyObject* genome, int n_in, int n_out, bool recurrent, PyObject* scalar, PyObject* native_ids) {
    const Names& N = names();
    Ref nodes(attr(genome, N.nodes)), conns(attr(genome, N.connections));
    if (!PyDict_CheckExact(nodes.p) || !PyDict_CheckExact(conns.p)) throw Reject{};

    // enabled links per target node, in genome order
    std::unordered_map<long long, std::vector<Link>> incoming;
    Py_ssize_t pos = 0;
    PyObject *key, *gene;
    while (PyDict_Next(conns.p, &pos, &key, &gene)) {
        Ref en(attr(gene, N.enabled));
        const int on = PyObject_IsTrue(en.p);
        if (on < 0) throw Reject{};
        if (!on) continue;
        if (!PyTuple_Check(key) || PyTuple_GET_SIZE(key) != 2) throw Reject{};
        const long long i = as_key(PyTuple_GET_ITEM(key, 0)), o = as_key(PyTuple_GET_ITEM(key, 1));
        Ref w(attr(gene, N.weight));
        incoming[o].push_back({i, as_double(w.p)});
    }
    auto has_node = [&](long long k) {
        Ref kk(PyLong_FromLongLong(k));
        if (!kk.p) throw Reject{};
        PyObject* g = PyDict_GetItemWithError(nodes.p, kk.p);  // borrowed
        if (!g && PyErr_Occurred()) throw Reject{};
        return g;
    };
    static const std::vector<Link> none;
    auto links_of = [&](long long k) -> const std::vector<Link>& {
        auto it = incoming.find(k);
        return it == incoming.end() ? none : it->second;
    };

    // iterative DFS from the outputs: post-order is a topological order; meeting a node still on
    // the stack is a cycle
    std::unordered_map<long long, int> state;  // 1 on the stack, 2 done
    std::vector<long long> order;
    bool cyclic = false;
    for (long long root = 0; root < n_out; ++root) {
        if (!has_node(root)) throw Reject{};
        if (state.count(root)) continue;
        state[root] = 1;
        std::vector<std::pair<long long, size_t>> stack{{root, 0}};
        while (!stack.empty()) {
            auto& [node, next] = stack.back();
            const std::vector<Link>& ls = links_of(node);
            bool pushed = false;
            while (next < ls.size()) {
                const long long i = ls[next++].src;
                if (i < 0) {
                    if (i < -n_in) throw Reject{};
                    continue;
                }
                auto st = state.find(i);
                if (st == state.end()) {
                    if (!has_node(i)) throw Reject{};
                    state[i] = 1;
                    stack.push_back({i, 0});
                    pushed = true;
                    break;
                }
                if (st->second == 1) cyclic = true;
            }
            if (!pushed) {
                state[stack.back().first] = 2;
                order.push_back(stack.back().first);
                stack.pop_back();
            }
        }
    }
    if (cyclic && !recurrent) throw Reject{};

    std::vector<long long> keys, zero;
    if (recurrent) {
        for (long long k : order) (incoming.count(k) ? keys : zero).push_back(k);
        std::sort(keys.begin(), keys.end());
    } else {
        keys = order;
    }
    std::unordered_map<long long, int32_t> slot;
    for (size_t j = 0; j < keys.size(); ++j) slot[keys[j]] = n_in + static_cast<int32_t>(j);
    for (size_t j = 0; j < zero.size(); ++j) slot[zero[j]] = n_in + static_cast<int32_t>(keys.size() + j);

    Program p;
    p.num_inputs = n_in;
    p.start.push_back(0);
    for (long long k : keys) {
        PyObject* ng = has_node(k);
        Ref act(attr(ng, N.activation)), agg(attr(ng, N.aggregation));
        if (!PyUnicode_Check(agg.p) || PyUnicode_Compare(agg.p, N.sum) != 0) throw Reject{};
        if (PyErr_Occurred()) throw Reject{};
        PyObject* fn = PyDict_GetItemWithError(scalar, act.p);  // borrowed
        if (!fn) throw Reject{};
        PyObject* id = PyDict_GetItemWithError(native_ids, fn);  // borrowed
        if (!id) throw Reject{};
        Ref b(attr(ng, N.bias)), r(attr(ng, N.response));
        p.act.push_back(static_cast<int32_t>(as_key(id)));
        p.bias.push_back(as_double(b.p));
        p.response.push_back(as_double(r.p));
        for (const Link& l : links_of(k)) {
            p.src.push_back(l.src < 0 ? static_cast<int32_t>(-l.src - 1) : slot.at(l.src));
            p.weight.push_back(l.weight);
        }
        p.start.push_back(static_cast<int32_t>(p.src.size()));
    }
    for (size_t j = 0; j < zero.size(); ++j) {  // never evaluated: 0.0 throughout
        p.act.push_back(kZero);
        p.bias.push_back(0.0);
        p.response.push_back(1.0);
        p.start.push_back(static_cast<int32_t>(p.src.size()));
    }
    for (long long k = 0; k < n_out; ++k) p.out.push_back(slot.at(k));
    p.validate(!recurrent);
    return p;
}

}  // namespace

std::optional<Program> read_genome(PyObject* genome, int num_inputs, int num_outputs, bool recurrent,
                                   PyObject* scalar, PyObject* native_ids) {
    try {
        return read(genome, num_inputs, num_outputs, recurrent, scalar, native_ids);
    } catch (const Reject&) {
    } catch (const std::exception&) {
    }
    PyErr_Clear();
    return std::nullopt;
}

}  // namespace cppn
