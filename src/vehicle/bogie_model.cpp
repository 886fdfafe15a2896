#include "railvib/vehicle/bogie_model.hpp"

#include <complex>

#include "railvib/contact/hertz.hpp"
#include "railvib/core/units.hpp"

namespace railvib::vehicle {

BogieModel::BogieModel(const BogieTypeParams& type, double axle_spacing)
    : type_(type), axle_spacing_(axle_spacing) {
  constexpr double kHalf = 0.5;  // one-rail half model
  const int c = Index(BogieDof::kCarBody), b = Index(BogieDof::kBogie),
            th = Index(BogieDof::kBogiePitch);
  const int w[2] = {Index(BogieDof::kWheel1), Index(BogieDof::kWheel2)};

  mass_.setZero();
  mass_(c, c) = kHalf * type.car_body_mass;
  mass_(b, b) = kHalf * type.bogie_mass;
  mass_(th, th) = kHalf * type.bogie_pitch_inertia;
  mass_(w[0], w[0]) = kHalf * type.wheelset_mass;
  mass_(w[1], w[1]) = kHalf * type.wheelset_mass;

  stiffness_.setZero();
  damping_.setZero();
  // Secondary suspension between car body and bogie centre.
  BogieVector u2 = BogieVector::Zero();
  u2(c) = 1.0;
  u2(b) = -1.0;
  stiffness_ += kHalf * type.secondary_stiffness * u2 * u2.transpose();
  damping_ += kHalf * type.secondary_damping * u2 * u2.transpose();
  // Primary suspension between the bogie point above wheelset i and the wheelset.
  const auto s = wheel_offsets();
  for (int i = 0; i < 2; ++i) {
    BogieVector u1 = BogieVector::Zero();
    u1(b) = 1.0;
    u1(th) = s[i];
    u1(w[i]) = -1.0;
    stiffness_ += kHalf * type.primary_stiffness * u1 * u1.transpose();
    damping_ += kHalf * type.primary_damping * u1 * u1.transpose();
  }
  gravity_ = units::kGravity * mass_.diagonal();
  gravity_(th) = 0.0;
}

double BogieModel::static_wheel_load() const { return 0.5 * StaticAxleLoad(type_); }

Eigen::Matrix2cd BogieModel::WheelReceptance(double omega) const {
  using Complex = std::complex<double>;
  static_assert(Index(BogieDof::kWheel1) == 3 && Index(BogieDof::kWheel2) == 4, "the wheels are the last two DOFs");
  const Eigen::Matrix<Complex, 5, 5> d = stiffness_.cast<Complex>() + Complex(0.0, omega) * damping_.cast<Complex>() -
                                         omega * omega * mass_.cast<Complex>();
  const Eigen::Matrix3cd dbb = d.topLeftCorner<3, 3>();
  // |det D_bb| against the scale of its entries cubed: below 1e-12, D_bb is singular
  // to working precision.
  const double scale = dbb.cwiseAbs().maxCoeff();
  Eigen::Matrix3cd dbb_inv;
  bool invertible = false;
  dbb.computeInverseWithCheck(dbb_inv, invertible, 1e-12 * scale * scale * scale);
  if (invertible) {
    const Eigen::Matrix2cd schur =
        d.bottomRightCorner<2, 2>() - d.bottomLeftCorner<2, 3>() * (dbb_inv * d.topRightCorner<3, 2>());
    return schur.inverse();
  }
  Eigen::Matrix<Complex, 5, 2> e = Eigen::Matrix<Complex, 5, 2>::Zero();
  e(3, 0) = 1.0;
  e(4, 1) = 1.0;
  const Eigen::Matrix<Complex, 5, 2> x = d.partialPivLu().solve(e);
  return x.bottomRows<2>();
}

const char* BogieModel::DofName(int i) {
  static const char* kNames[] = {"car_body", "bogie", "bogie_pitch", "wheel_1", "wheel_2"};
  return kNames[i];
}

double HertzCoefficient(const ContactParams& contact, const BogieTypeParams& type) {
  if (contact.model == "hertz_given") return contact.hertz_coefficient;
  return contact::JenkinsHertzCoefficient(type.wheel_radius);
}

double ContactStiffness(const BogieModel& bogie, double hertz_coefficient) {
  return contact::LinearisedHertzStiffness(bogie.static_wheel_load(), hertz_coefficient);
}

double ContactStiffness(const ContactParams& contact, const BogieModel& bogie) {
  return ContactStiffness(bogie, HertzCoefficient(contact, bogie.params()));
}

}  // namespace railvib::vehicle
