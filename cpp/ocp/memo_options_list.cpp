#include "memo_options_list.hpp"

namespace landing {

template <class T, class Lookup>
bool MemoOptionsList::remembered(Memo<T>& memo, const std::string& tag, const std::string& prefix, T& value,
                                 Lookup lookup) {
  std::vector<Answer<T>>& answers = memo[tag];
  for (const Answer<T>& a : answers) {
    if (a.prefix == prefix) {
      value = a.value;
      return a.found;
    }
  }
  const bool found = lookup();  // Ipopt's own; it throws on an unknown option, which is then not remembered
  answers.push_back({prefix, found, value});
  return found;
}

bool MemoOptionsList::GetStringValue(const std::string& tag, std::string& value, const std::string& prefix) const {
  return remembered(strings_, tag, prefix, value, [&] { return OptionsList::GetStringValue(tag, value, prefix); });
}

bool MemoOptionsList::GetEnumValue(const std::string& tag, Ipopt::Index& value, const std::string& prefix) const {
  return remembered(enums_, tag, prefix, value, [&] { return OptionsList::GetEnumValue(tag, value, prefix); });
}

bool MemoOptionsList::GetNumericValue(const std::string& tag, Ipopt::Number& value, const std::string& prefix) const {
  return remembered(numbers_, tag, prefix, value, [&] { return OptionsList::GetNumericValue(tag, value, prefix); });
}

bool MemoOptionsList::GetIntegerValue(const std::string& tag, Ipopt::Index& value, const std::string& prefix) const {
  return remembered(integers_, tag, prefix, value, [&] { return OptionsList::GetIntegerValue(tag, value, prefix); });
}

bool MemoOptionsList::SetStringValue(const std::string& tag, const std::string& value, bool allow_clobber,
                                     bool dont_print) {
  forget();
  return OptionsList::SetStringValue(tag, value, allow_clobber, dont_print);
}

bool MemoOptionsList::SetNumericValue(const std::string& tag, Ipopt::Number value, bool allow_clobber,
                                      bool dont_print) {
  forget();
  return OptionsList::SetNumericValue(tag, value, allow_clobber, dont_print);
}

bool MemoOptionsList::SetIntegerValue(const std::string& tag, Ipopt::Index value, bool allow_clobber,
                                      bool dont_print) {
  forget();
  return OptionsList::SetIntegerValue(tag, value, allow_clobber, dont_print);
}

bool MemoOptionsList::UnsetValue(const std::string& tag) {
  forget();
  return OptionsList::UnsetValue(tag);
}

void MemoOptionsList::clear() {
  forget();
  OptionsList::clear();
}

void MemoOptionsList::SetRegisteredOptions(const Ipopt::SmartPtr<Ipopt::RegisteredOptions> reg_options) {
  forget();
  OptionsList::SetRegisteredOptions(reg_options);
}

Ipopt::OptionsList& MemoOptionsList::operator=(const Ipopt::OptionsList& source) {
  forget();
  return OptionsList::operator=(source);
}

void MemoOptionsList::forget() {
  strings_.clear();
  enums_.clear();
  integers_.clear();
  numbers_.clear();
}

}  // namespace landing
