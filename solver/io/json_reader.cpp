// The JSON reading layer's reads and messages (json_reader.h); RFC 6901 for the pointers.
#include "solver/io/json_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <vector>

#include "solver/core/errors.h"

namespace stoke {

using json = nlohmann::json;

std::string escapeToken(const std::string& key)
{
    std::string out;
    out.reserve(key.size());
    for (char c : key) {
        if (c == '~') {
            out += "~0";
        } else if (c == '/') {
            out += "~1";
        } else {
            out += c;
        }
    }
    return out;
}

std::string childPointer(const std::string& ptr, const std::string& key)
{
    return ptr + "/" + escapeToken(key);
}

std::string childPointer(const std::string& ptr, size_t index)
{
    return ptr + "/" + std::to_string(index);
}

std::string dumpShort(const json& v)
{
    std::string s = v.dump(-1, ' ', false, json::error_handler_t::replace);
    constexpr size_t kMaxChars = 80;
    if (s.size() > kMaxChars) {
        s = s.substr(0, kMaxChars - 3) + "...";
    }
    return s;
}

std::string formatNumber(double x)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", x);
    return buf;
}

std::string quotedList(std::initializer_list<const char*> names)
{
    std::string out;
    for (const char* n : names) {
        out += (out.empty() ? "\"" : ", \"") + std::string(n) + "\"";
    }
    return out;
}

namespace {

// nlohmann keeps the last of two equal keys; a file with both is a mistake, so the parser
// callback tracks the pointer of the value being read and rejects the second one.
class DuplicateKeyCheck {
public:
    explicit DuplicateKeyCheck(const JsonReader& r) : mR(r) {}

    bool operator()(int /*depth*/, json::parse_event_t event, json& parsed)
    {
        switch (event) {
        case json::parse_event_t::object_start:
        case json::parse_event_t::array_start:
            enterChild();
            mStack.push_back(Level{event == json::parse_event_t::object_start, {}, {}, 0});
            break;
        case json::parse_event_t::key: {
            Level& top = mStack.back();
            const std::string key = parsed.get<std::string>();
            if (!top.keys.insert(key).second) {
                mR.fail(pointer() + "/" + escapeToken(key), "duplicate key");
            }
            top.label = escapeToken(key);
            break;
        }
        case json::parse_event_t::value:
            enterChild();
            break;
        case json::parse_event_t::object_end:
        case json::parse_event_t::array_end:
            mStack.pop_back();
            break;
        }
        return true;
    }

private:
    struct Level {
        bool isObject;
        std::set<std::string> keys;
        std::string label;  // the pointer token of the child being read
        size_t count;       // array elements seen so far
    };

    void enterChild()
    {
        if (!mStack.empty() && !mStack.back().isObject) {
            mStack.back().label = std::to_string(mStack.back().count++);
        }
    }
    std::string pointer() const
    {
        std::string p;
        for (size_t i = 0; i + 1 < mStack.size(); ++i) {
            p += "/" + mStack[i].label;
        }
        return p;
    }

    const JsonReader& mR;
    std::vector<Level> mStack;
};

}  // namespace

json JsonReader::parse(const std::string& text) const
{
    try {
        return json::parse(text, DuplicateKeyCheck(*this), /*allow_exceptions=*/true);
    } catch (const json::parse_error& e) {
        // e.byte counts from 1 and points at the last character read.
        const size_t offset = std::min<size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
        const size_t line = 1 + size_t(std::count(text.begin(), text.begin() + offset, '\n'));
        const size_t lineStart = offset == 0 ? std::string::npos : text.rfind('\n', offset - 1);
        const size_t column = lineStart == std::string::npos ? offset + 1 : offset - lineStart;
        // Drop nlohmann's "[json.exception.parse_error.101] parse error at line 1, column 2: ".
        std::string reason = e.what();
        const size_t head = reason.find("parse error");
        if (head != std::string::npos) {
            const size_t colon = reason.find(": ", head);
            if (colon != std::string::npos) {
                reason = reason.substr(colon + 2);
            }
        }
        constexpr size_t kMaxReason = 120;
        if (reason.size() > kMaxReason) {
            reason = reason.substr(0, kMaxReason - 3) + "...";
        }
        throw SceneError(mFile + ": invalid JSON at line " + std::to_string(line) + ", column " +
                         std::to_string(column) + ": " + reason);
    } catch (const json::exception& e) {
        // Not a syntax error but a value nlohmann cannot hold (a number beyond a double, found by
        // tests/fuzz/fuzz_scene), which carries no position. Drop its "[json.exception...] ".
        std::string reason = e.what();
        const size_t tag = reason.find("] ");
        if (tag != std::string::npos) reason = reason.substr(tag + 2);
        throw SceneError(mFile + ": invalid JSON: " + reason);
    }
}

void JsonReader::fail(const std::string& ptr, const std::string& what) const
{
    throw SceneError(mFile + ": " + (ptr.empty() ? std::string("/") : ptr) + ": " + what);
}

void JsonReader::expected(const std::string& ptr, const std::string& phrase, const json& got) const
{
    fail(ptr, "expected " + phrase + ", got " + dumpShort(got));
}

double JsonReader::number(const json& v, const std::string& ptr, const std::string& phrase,
                          const NumberCheck& ok) const
{
    if (!v.is_number()) {
        expected(ptr, phrase, v);
    }
    const double x = v.get<double>();
    if (!std::isfinite(x) || std::fabs(x) > double(std::numeric_limits<float>::max()) || !ok(x)) {
        expected(ptr, phrase, v);
    }
    return x;
}

long long JsonReader::integer(const json& v, const std::string& ptr, const std::string& phrase, long long lo,
                              long long hi) const
{
    if (!v.is_number_integer()) {
        expected(ptr, phrase, v);
    }
    if (v.is_number_unsigned()) {
        const auto u = v.get<unsigned long long>();
        if (u > static_cast<unsigned long long>(hi)) {
            expected(ptr, phrase, v);
        }
    }
    const auto x = v.get<long long>();
    if (x < lo || x > hi) {
        expected(ptr, phrase, v);
    }
    return x;
}

Vec3 JsonReader::vec3(const json& v, const std::string& ptr, const std::string& phrase, const NumberCheck& ok) const
{
    if (!v.is_array() || v.size() != 3) {
        expected(ptr, phrase, v);
    }
    Vec3 out;
    for (int a = 0; a < 3; ++a) {
        const json& e = v[size_t(a)];
        // The whole array is the value named, so that the message shows which component is off.
        if (!e.is_number()) {
            expected(ptr, phrase, v);
        }
        const double x = e.get<double>();
        if (!std::isfinite(x) || std::fabs(x) > double(std::numeric_limits<float>::max()) || !ok(x)) {
            expected(ptr, phrase, v);
        }
        out[a] = float(x);
    }
    return out;
}

Vec3 JsonReader::vec3(const json& v, const std::string& ptr, const char* unit) const
{
    return vec3(v, ptr, std::string("an array of 3 numbers (") + unit + ")", [](double) { return true; });
}

int JsonReader::choice(const json& v, const std::string& ptr, std::initializer_list<const char*> names) const
{
    if (v.is_string()) {
        int i = 0;
        for (const char* n : names) {
            if (v.get<std::string>() == n) {
                return i;
            }
            ++i;
        }
    }
    expected(ptr, "one of " + quotedList(names), v);
}

bool JsonReader::boolean(const json& v, const std::string& ptr) const
{
    if (!v.is_boolean()) {
        expected(ptr, "true or false", v);
    }
    return v.get<bool>();
}

JsonObject::JsonObject(const JsonReader& r, const json& v, std::string ptr, const char* phrase)
    : mR(r), mV(v), mPtr(std::move(ptr))
{
    if (!v.is_object()) {
        r.expected(mPtr, phrase, v);
    }
}

JsonObject::JsonObject(const JsonReader& r, const json& v, std::string ptr, std::initializer_list<const char*> allowed,
                       const char* phrase)
    : JsonObject(r, v, std::move(ptr), phrase)
{
    allowOnly(allowed);
}

void JsonObject::allowOnly(std::initializer_list<const char*> allowed) const
{
    std::vector<std::string> keys(allowed.begin(), allowed.end());
    std::sort(keys.begin(), keys.end());
    for (auto it = mV.begin(); it != mV.end(); ++it) {
        if (!std::binary_search(keys.begin(), keys.end(), it.key())) {
            std::string list;
            for (const std::string& k : keys) {
                list += (list.empty() ? "" : ", ") + k;
            }
            mR.fail(child(it.key()), "unknown key (expected one of: " + list + ")");
        }
    }
}

const json* JsonObject::find(const char* key) const
{
    const auto it = mV.find(key);
    return it == mV.end() ? nullptr : &*it;
}

const json& JsonObject::require(const char* key) const
{
    const json* v = find(key);
    if (!v) {
        mR.fail(mPtr, std::string("missing required key \"") + key + "\"");
    }
    return *v;
}

}  // namespace stoke
